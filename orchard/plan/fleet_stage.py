"""The fleet stage: tree sides become work units, split over robots, expanded to routes.

A unit's service time is its closed loop (access point -> zones -> access
point). A robot's last unit needs no way out, so the makespan lower bound is
computed with each unit's exit move taken off its service time; it is the
larger of the fleet bound (:func:`orchard.fleet.makespan_lower_bound`) and the
largest tree's total, since the two sides of a tree are never worked at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from orchard.errors import InputError
from orchard.fleet import (
    AisleLayout,
    AislePoint,
    WorkUnit,
    drive_path,
    headland_depots,
    makespan_lower_bound,
    split_work,
)
from orchard.fleet.robot import Robot
from orchard.fleet.work import UnitArrays
from orchard.params import PlanParams
from orchard.plan.results import RobotRoute, SidePlan, TreePlan, ZonePlan
from orchard.plan.routes import DrivePath, expand_route
from orchard.reach.sides import carry_height_m
from orchard.world.tree import World


def _unit_zones(trees: Sequence[TreePlan]) -> list[tuple[str, SidePlan, tuple[ZonePlan, ...]]]:
    out = []
    for tp in trees:
        for side in tp.sides:
            out.append((tp.tree, side, tuple(tp.zones[i] for i in side.zones)))
    return out


def _exit_s(side: SidePlan, robot: Robot) -> float:
    return side.moves[-1].length_m / robot.shoulder_speed_m_s


def _aisle_drive(layout: AisleLayout, z_m: float) -> DrivePath:
    def point(xyz: np.ndarray) -> AislePoint:
        aisle = int(round((float(xyz[1]) - layout.row0_y_m) / layout.row_spacing_m + 0.5))
        return AislePoint(aisle, float(xyz[0]))

    def drive(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        xy, _ = drive_path(layout, point(a), point(b))
        return np.column_stack([xy, np.full(len(xy), z_m)])

    return drive


def _row_routes(
    world: World, robot: Robot, params: PlanParams, units: list
) -> tuple[tuple[RobotRoute, ...], float]:
    layout = AisleLayout.from_world(world)
    z = carry_height_m(robot)
    row_of = {t.id: t.row for t in world.trees}
    work = [
        WorkUnit(
            id=side.unit,
            tree=tree,
            aisle=layout.side_aisle(row_of[tree], side.side),
            x_m=float(side.access_xyz[0]),
            service_s=side.service_s,
            shoulder_xy=tuple((float(z.center[0]), float(z.center[1])) for z in zones),
        )
        for tree, side, zones in units
    ]
    depots = headland_depots(layout, params.fleet)
    fleet = split_work(
        work,
        depots,
        layout,
        robot.drive_speed_m_s,
        safety_distance_m=robot.safety_distance_m,
        seed=params.seed,
    )
    drive = _aisle_drive(layout, z)
    routes = []
    for r, timeline in enumerate(fleet.timelines):
        depot = np.array([depots[r].x_m, float(layout.aisle_y(depots[r].aisle)), z])
        chosen = [(units[s.unit][1], units[s.unit][2]) for s in timeline.steps]
        arrive = [s.work_start_s for s in timeline.steps]
        routes.append(expand_route(f"r{r}", depot, chosen, arrive, drive, robot))
    reduced = [
        replace(w, service_s=max(0.0, w.service_s - _exit_s(side, robot)))
        for w, (_, side, _) in zip(work, units, strict=True)
    ]
    bound = makespan_lower_bound(
        UnitArrays.of(reduced, layout), depots, layout, robot.drive_speed_m_s
    )
    # The sides of one tree are never worked at the same time, whoever works them.
    per_tree: dict[str, float] = {}
    for w in reduced:
        per_tree[w.tree] = per_tree.get(w.tree, 0.0) + w.service_s
    return tuple(routes), max(bound, max(per_tree.values(), default=0.0))


def _free_routes(
    world: World, robot: Robot, params: PlanParams, units: list
) -> tuple[tuple[RobotRoute, ...], float]:
    """A free-standing tree: robot r0 works it from its access point; others stay idle."""
    if len(units) > 1:
        raise InputError(
            f"world {world.name!r} has {len(world.trees)} trees but no rows; "
            "describe several trees as orchard rows",
            world.source or None,
        )

    def drive(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.vstack([a, b])

    routes = []
    bound = 0.0
    for r in range(params.fleet):
        if r == 0 and units:
            side, zones = units[0][1], units[0][2]
            depot = side.access_xyz.copy()
            routes.append(expand_route("r0", depot, [(side, zones)], [0.0], drive, robot))
            bound = side.service_s - _exit_s(side, robot)
        else:
            depot = units[0][1].access_xyz.copy() if units else np.zeros(3)
            routes.append(RobotRoute(f"r{r}", depot, (), 0.0))
    return tuple(routes), bound


def fleet_routes(
    world: World, robot: Robot, params: PlanParams, trees: Sequence[TreePlan]
) -> tuple[tuple[RobotRoute, ...], float]:
    """Routes for ``params.fleet`` robots and a lower bound on their makespan."""
    units = _unit_zones(trees)
    if world.rows:
        return _row_routes(world, robot, params, units)
    return _free_routes(world, robot, params, units)
