"""A plan made in a world's row frame, turned back into the world's coordinates.

A world whose rows do not run along x is planned in its row frame
(:mod:`orchard.world.frame`; :func:`orchard.plan.tasks.tree_tasks` turns its trees);
every point the plan holds (zone centres, access points, shoulder paths, depots, the
bases' stands) is then turned back. Lengths, times and everything else are the same
in both.
"""

from __future__ import annotations

from dataclasses import replace

from orchard.plan.results import (
    Plan,
    PlannedMove,
    RobotRoute,
    RouteStep,
    TreePlan,
)
from orchard.world.frame import RowFrame


def _move(m: PlannedMove, frame: RowFrame) -> PlannedMove:
    return replace(m, path=frame.to_world(m.path))


def _tree(tp: TreePlan, frame: RowFrame) -> TreePlan:
    zones = tuple(replace(z, center=frame.to_world(z.center)) for z in tp.zones)
    sides = tuple(
        replace(
            s,
            access_xyz=frame.to_world(s.access_xyz),
            moves=tuple(_move(m, frame) for m in s.moves),
        )
        for s in tp.sides
    )
    return replace(tp, zones=zones, sides=sides)


def _step(step: RouteStep, frame: RowFrame) -> RouteStep:
    access = None if step.access_xy is None else frame.to_world(step.access_xy)
    return replace(
        step,
        move=_move(step.move, frame),
        base_xy=frame.to_world(step.base_xy),
        access_xy=access,
    )


def _route(route: RobotRoute, frame: RowFrame) -> RobotRoute:
    return replace(
        route,
        depot=frame.to_world(route.depot),
        steps=tuple(_step(s, frame) for s in route.steps),
    )


def in_world_frame(plan: Plan) -> Plan:
    """``plan``, whose points are in its world's row frame, in the world's coordinates
    (a world without a frame: the plan as it is)."""
    frame = plan.world.frame
    if frame is None:
        return plan
    return replace(
        plan,
        trees=tuple(_tree(tp, frame) for tp in plan.trees),
        routes=tuple(_route(r, frame) for r in plan.routes),
    )
