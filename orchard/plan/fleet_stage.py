"""The fleet stage: tree sides become work units, split over robots, expanded to routes.

A unit's service time is its closed loop (access point -> zones -> access
point) plus the robot's setup time once per zone (``Robot.zone_setup_s``). A
robot's last unit needs no way out, so the makespan lower bound is computed with
each unit's exit move taken off its service time; it is
:func:`orchard.fleet.bounds.fleet_lower_bound` (the safety rules included; the
bound without them is kept as ``old_s``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from orchard.errors import InputError
from orchard.fleet import (
    AisleLayout,
    AislePoint,
    WorkUnit,
    drive_path,
    headland_depots,
    split_work,
)
from orchard.fleet.bounds import FleetBound, fleet_lower_bound
from orchard.fleet.layout import arm_face
from orchard.fleet.robot import Robot
from orchard.fleet.split import FleetPlan
from orchard.fleet.work import UnitArrays
from orchard.params import PlanParams
from orchard.plan.base_moves import base_legs_m, base_stops, base_wait_s
from orchard.plan.results import RobotRoute, SidePlan, TreePlan, ZonePlan
from orchard.plan.routes import DrivePath, expand_route
from orchard.reach.sides import carry_height_m
from orchard.world.frame import frame_ground
from orchard.world.ground import Ground
from orchard.world.tree import World


@dataclass(frozen=True, eq=False)
class RobotStart:
    """Where and when a robot starts (a continuation plan, ``orchard replan``).

    ``lead_in`` is the shoulder's way from where it stands (``lead_in[0]``) to the
    point its base drives from (``lead_in[-1]``: a point of an aisle at carry height,
    or a free tree's access point); the robot may move from ``ready_s`` on.
    """

    id: str
    lead_in: np.ndarray  # (p, 3), p >= 1
    ready_s: float

    def lead_s(self, robot: Robot) -> float:
        path = np.asarray(self.lead_in, dtype=np.float64)
        return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) / robot.shoulder_speed_m_s


def _default_starts(depots: Sequence[np.ndarray]) -> list[RobotStart]:
    return [RobotStart(f"r{r}", np.asarray(d)[None, :], 0.0) for r, d in enumerate(depots)]


def _started_route(
    start: RobotStart,
    chosen: Sequence[tuple[SidePlan, Sequence[ZonePlan]]],
    arrive: Sequence[float],
    drive: DrivePath,
    robot: Robot,
) -> RobotRoute:
    """The route of a robot that starts as ``start`` says, working ``chosen``."""
    return expand_route(
        start.id,
        start.lead_in[0],
        chosen,
        arrive,
        drive,
        robot,
        lead_in=start.lead_in,
        clock_s=start.ready_s,
    )


def _unit_zones(trees: Sequence[TreePlan]) -> list[tuple[str, SidePlan, tuple[ZonePlan, ...]]]:
    out = []
    for tp in trees:
        for side in tp.sides:
            out.append((tp.tree, side, tuple(tp.zones[i] for i in side.zones)))
    return out


def _exit_s(side: SidePlan, zones: Sequence[ZonePlan], robot: Robot) -> float:
    """The side's way out: its last move, the base driving back to the access point."""
    last = side.moves[-1].length_m
    return last / robot.shoulder_speed_m_s + base_wait_s(last, _base_legs(side, zones)[-1], robot)


def _occupied_xy(side: SidePlan, zones: Sequence[ZonePlan]) -> tuple[tuple[float, float], ...]:
    """The points a side's work occupies besides its access point: its zone centres,
    and the base's stops where the base follows the shoulder along the aisle."""
    points = [(float(z.center[0]), float(z.center[1])) for z in zones]
    access = side.access_xyz[:2]
    points += [(float(x), float(y)) for x, y in _stops(side, zones) if abs(x - access[0]) > 0]
    return tuple(points)


def _stops(side: SidePlan, zones: Sequence[ZonePlan]) -> np.ndarray:
    return base_stops(side.access_xyz, np.array([z.center for z in zones]), side.base_follows_m)


def _base_legs(side: SidePlan, zones: Sequence[ZonePlan]) -> np.ndarray:
    return base_legs_m(side.access_xyz, _stops(side, zones))


def _aisle_of(layout: AisleLayout, xyz: np.ndarray) -> int:
    return layout.aisle_of_y(float(xyz[1]))


def _above_ground(x_m: float, y_m: float, z_m: float, ground: Ground) -> np.ndarray:
    return np.array([x_m, y_m, z_m + ground.height_m(np.array([x_m, y_m]))])


def _aisle_drive(
    layout: AisleLayout, z_m: float, ground: Ground, faces: Sequence[int]
) -> DrivePath:
    """The drives of one robot's route, in order: ``faces[i]`` is the heading its base
    needs at its ``i``-th unit (0: either), so a drive between opposite headings on one
    aisle turns in a headland (:func:`orchard.fleet.drive_path`). The shoulder rides
    ``z_m`` above the ground."""
    headings = iter([0, *faces])
    previous = [next(headings)]

    def point(xyz: np.ndarray) -> AislePoint:
        return AislePoint(_aisle_of(layout, xyz), float(xyz[0]))

    def drive(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        face = next(headings)
        xy, _ = drive_path(layout, point(a), point(b), turn=previous[0] * face < 0)
        previous[0] = face
        return np.column_stack([xy, z_m + ground.heights_m(xy)])

    return drive


@dataclass(frozen=True, eq=False)
class FleetResult:
    """The fleet stage's routes, its certified bound (term by term) and the split."""

    routes: tuple[RobotRoute, ...]
    bound: FleetBound
    split: FleetPlan | None  # None for a free-standing tree


def _service_s(side: SidePlan, zones: Sequence[ZonePlan], robot: Robot) -> float:
    return side.service_s + len(zones) * robot.zone_setup_s


def _row_routes(
    world: World,
    robot: Robot,
    params: PlanParams,
    units: list,
    starts: Sequence[RobotStart] | None,
) -> FleetResult:
    layout = AisleLayout.from_world(world)
    z = carry_height_m(robot)
    ground = frame_ground(world)
    row_of = {t.id: t.row for t in world.trees}
    work = [
        WorkUnit(
            id=side.unit,
            tree=tree,
            aisle=layout.side_aisle(row_of[tree], side.side),
            x_m=float(side.access_xyz[0]),
            service_s=_service_s(side, zones, robot),
            shoulder_xy=_occupied_xy(side, zones),
            face=arm_face(robot.side, side.side),
        )
        for tree, side, zones in units
    ]
    if starts is None:
        home = headland_depots(layout, params.fleet)
        starts = _default_starts(
            [_above_ground(d.x_m, float(layout.aisle_y(d.aisle)), z, ground) for d in home]
        )
    depots = tuple(
        AislePoint(
            _aisle_of(layout, s.lead_in[-1]),
            float(s.lead_in[-1][0]),
            ready_s=s.ready_s + s.lead_s(robot),
        )
        for s in starts
    )
    fleet = split_work(
        work,
        depots,
        layout,
        robot.drive_speed_m_s,
        safety_distance_m=robot.safety_distance_m,
        seed=params.seed,
    )
    routes = []
    for start, timeline in zip(starts, fleet.timelines, strict=True):
        chosen = [(units[s.unit][1], units[s.unit][2]) for s in timeline.steps]
        arrive = [s.work_start_s for s in timeline.steps]
        drive = _aisle_drive(layout, z, ground, [work[s.unit].face for s in timeline.steps])
        routes.append(_started_route(start, chosen, arrive, drive, robot))
    reduced = [
        replace(w, service_s=max(0.0, w.service_s - _exit_s(side, zones, robot)))
        for w, (_, side, zones) in zip(work, units, strict=True)
    ]
    bound = fleet_lower_bound(
        UnitArrays.of(reduced, layout),
        depots,
        layout,
        robot.drive_speed_m_s,
        robot.safety_distance_m,
        row_of_unit=np.array([row_of[tree] for tree, _, _ in units], dtype=np.int64),
    )
    return FleetResult(tuple(routes), bound, fleet)


def _free_routes(
    world: World,
    robot: Robot,
    params: PlanParams,
    units: list,
    starts: Sequence[RobotStart] | None,
) -> FleetResult:
    """A free-standing tree: one robot works it from its access point (``r0``, or with
    ``starts`` the one that can be there first); the others stay idle."""
    if len(units) > 1:
        raise InputError(
            f"world {world.name!r} has {len(world.trees)} trees but no rows; "
            "describe several trees as orchard rows",
            world.source or None,
        )

    def drive(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.vstack([a, b])

    access = units[0][1].access_xyz.copy() if units else np.zeros(3)
    if starts is None:
        starts = _default_starts([access] * params.fleet)

    def arrival(s: RobotStart) -> float:
        return (
            s.ready_s
            + s.lead_s(robot)
            + float(np.linalg.norm(access - s.lead_in[-1])) / (robot.drive_speed_m_s)
        )

    worker = min(range(len(starts)), key=lambda r: (arrival(starts[r]), r)) if units else -1
    routes = []
    bound = 0.0
    for r, start in enumerate(starts):
        chosen = [(units[0][1], units[0][2])] if r == worker else []
        arrive = [arrival(start)] if r == worker else []
        routes.append(_started_route(start, chosen, arrive, drive, robot))
        if r == worker:
            side, zones = units[0][1], units[0][2]
            bound = _service_s(side, zones, robot) - _exit_s(side, zones, robot)
    # One unit on one robot: every term is that unit's work.
    return FleetResult(tuple(routes), FleetBound(bound, bound, bound, bound, bound), None)


def fleet_result(
    world: World,
    robot: Robot,
    params: PlanParams,
    trees: Sequence[TreePlan],
    *,
    starts: Sequence[RobotStart] | None = None,
) -> FleetResult:
    """Routes for ``params.fleet`` robots, the certified makespan bound and the split.

    ``starts`` (a continuation): one entry per robot that can work, in route order,
    instead of ``params.fleet`` robots at their depots from time 0; the bound then
    counts the work from each robot's start on (add the start time for a bound on
    the finish)."""
    units = _unit_zones(trees)
    if starts is not None and not starts:
        raise InputError("no robot can work: every robot is down")
    if world.rows:
        return _row_routes(world, robot, params, units, starts)
    return _free_routes(world, robot, params, units, starts)


def fleet_routes(
    world: World,
    robot: Robot,
    params: PlanParams,
    trees: Sequence[TreePlan],
    *,
    starts: Sequence[RobotStart] | None = None,
) -> tuple[tuple[RobotRoute, ...], float]:
    """Routes for ``params.fleet`` robots (or ``starts``, see :func:`fleet_result`) and a
    lower bound on their makespan."""
    result = fleet_result(world, robot, params, trees, starts=starts)
    return result.routes, result.bound.value_s
