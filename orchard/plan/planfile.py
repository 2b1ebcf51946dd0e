"""The plan file: ``plan.json`` in the format of docs/plan-format.md (see ``folder`` for
the atomic write of the output folder).

Floats are rounded to nanometres / nanoseconds (9 decimals) so that the text is
stable; the same plan object always gives the same bytes.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from typing import Any

import numpy as np

from orchard.plan.results import Plan, RobotRoute
from orchard.reach.approach import arm_sweep

FORMAT = "orchard-plan/1"
OBSTACLES_FILE = "obstacles.ply"


def _r(x: float) -> float:
    value = round(float(x), 9)
    return 0.0 if value == 0 else value


def _xyz(p: np.ndarray) -> list[float]:
    return [_r(v) for v in np.asarray(p).reshape(-1)]


def _route(route: RobotRoute, plan: Plan) -> dict[str, Any]:
    robot = plan.robot
    return {
        "id": route.id,
        "model": robot.name,
        "depot": _xyz(route.depot),
        "reach_m": _r(robot.reach_m),
        "arm_radius_m": _r(robot.arm_radius_m),
        "arm_clearance_m": _r(robot.arm_clearance_m),
        "stem_allowance_m": _r(
            arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, plan.params.stem_allowance_m)[1]
        ),
        "shoulder_radius_m": _r(robot.shoulder_radius_m),
        "clearance_m": _r(robot.clearance_m),
        "shoulder_speed_m_s": robot.shoulder_speed_m_s,
        "drive_speed_m_s": robot.drive_speed_m_s,
        "arm_speed_m_s": robot.arm_speed_m_s,
        "pick_s": robot.pick_s,
        "safety_distance_m": robot.safety_distance_m,
        "setup_s": robot.zone_setup_s,
        "route": [
            {
                "zone": s.zone,
                "unit": s.unit,
                "base": _xyz(s.base_xy),
                "move": {
                    "path": [_xyz(p) for p in s.move.path],
                    "length_m": _r(s.move.length_m),
                    "time_s": _r(s.move_s),
                    "shoulder_m": _r(s.shoulder_m),
                    "drive_m": _r(s.drive_m),
                    "status": s.move.status,
                },
                "picks": list(s.picks),
                "arm_m": _r(s.arm_m),
                "start_s": _r(s.start_s),
                "end_s": _r(s.end_s),
            }
            for s in route.steps
        ],
        "finish_s": _r(route.finish_s),
    }


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The plan as JSON-ready data (the contract's fields and ours)."""
    world = plan.world
    apples, zones = [], []
    for tree in world.trees:
        for i, p in enumerate(tree.apple_xyz):
            apples.append(
                {
                    "id": f"{tree.id}-a{i}",
                    "tree": tree.id,
                    "xyz": _xyz(p),
                    "radius_m": _r(tree.apple_radius_m[i]),
                }
            )
    for tp in plan.trees:
        for z in tp.zones:
            zones.append(
                {
                    "id": z.id,
                    "tree": tp.tree,
                    "side": z.side,
                    "center": _xyz(z.center),
                    "apples": [f"{tp.tree}-a{a}" for a in sorted(z.picks)],
                }
            )
    unreachable = [
        {"apple": f"{tp.tree}-a{a}", "tree": tp.tree, "reason": reason}
        for tp in plan.trees
        for a, reason in tp.unreachable
    ]
    metrics = {k: (_r(v) if isinstance(v, float) else v) for k, v in asdict(plan.metrics).items()}
    return {
        "format": FORMAT,
        "world": {
            "name": world.name,
            "trees": len(world.trees),
            "apples": world.n_apples,
            "rows": [
                {
                    "index": r.index,
                    "y_m": _r(r.y_m),
                    "x_start_m": _r(r.x_start_m),
                    "x_end_m": _r(r.x_end_m),
                }
                for r in world.rows
            ],
            "row_spacing_m": _r(world.row_spacing_m),
            "tree_spacing_m": _r(world.tree_spacing_m),
            "headland_m": _r(world.headland_m),
            "tree_list": [{"id": t.id, "base": _xyz(t.base_xyz)} for t in world.trees],
        },
        "beta_m": _r(plan.beta_m),
        "zoning": plan.params.zoning,
        "seed": plan.params.seed,
        "obstacles": OBSTACLES_FILE,
        "apples": apples,
        "zones": zones,
        "robots": [_route(r, plan) for r in plan.routes],
        "unreachable": unreachable,
        "metrics": metrics,
    }


def dumps_plan(data: dict[str, Any]) -> str:
    """The text of ``plan.json`` for :func:`plan_to_dict` data."""
    return json.dumps(data, indent=1, sort_keys=False) + "\n"


def plan_json(plan: Plan) -> str:
    return dumps_plan(plan_to_dict(plan))
