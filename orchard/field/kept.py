"""Tree plans kept from a written plan: the trees nothing happened to keep their zones and moves.

A tree side's work is read back from the route steps that do it: the way in (the
first step's move from the side's access point on), the moves between its zones,
its zones' picks and arm paths, and the way out (the head of the robot's next
step, or, after a robot's last side, the way in retraced). Pick indices refer to
the tree's apple ids as listed by :func:`tree_apple_ids`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from orchard.field.state import XY_TOL_M, entry_start, unit_access
from orchard.fleet.robot import Robot
from orchard.plan.base_moves import base_follows_m, zones_service_s
from orchard.plan.results import PlannedMove, SidePlan, TreePlan, TreeStats, ZonePlan


def _points(path: Any) -> np.ndarray:
    return np.asarray(path, dtype=np.float64).reshape(-1, 3)


def _move(path: np.ndarray, status: str) -> PlannedMove:
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0
    return PlannedMove(path, length, "detour" if status == "detour" else "straight")


def _exit_head(path: np.ndarray, base_xy: np.ndarray) -> np.ndarray | None:
    """The head of the next step's path up to the end of its first run of waypoints on
    ``base_xy`` (the way out of the side to its access point)."""
    on = np.linalg.norm(path[:, :2] - base_xy[None, :2], axis=1) <= XY_TOL_M
    idx = np.flatnonzero(on)
    if not len(idx):
        return None
    j = int(idx[0])
    while j + 1 < len(path) and on[j + 1]:
        j += 1
    return path[: j + 1].copy()


def kept_tree(
    plan: Mapping[str, Any],
    tree: str,
    apple_ids: Sequence[str],
    robot: Robot,
    where: Mapping[str, tuple[int, int]],
) -> TreePlan | None:
    """The plan of ``tree`` as written, or None when a zone of it is on no route.
    ``where[zone id] = (robot index, step index)``."""
    index = {a: i for i, a in enumerate(apple_ids)}
    zones_in = [z for z in plan["zones"] if z["tree"] == tree]
    if any(z["id"] not in where for z in zones_in):
        return None
    by_unit: dict[str, list[tuple[int, int]]] = {}
    for z in zones_in:
        r, k = where[z["id"]]
        step = plan["robots"][r]["route"][k]
        by_unit.setdefault(str(step.get("unit", f"{tree}:{z.get('side', 'all')}")), []).append(
            (r, k)
        )
    zone_plans: list[ZonePlan] = []
    sides: list[SidePlan] = []
    for unit in sorted(by_unit, key=lambda u: (not u.endswith(":south"), u)):
        spots = sorted(by_unit[unit])
        r = spots[0][0]
        route = plan["robots"][r]["route"]
        ks = [k for _, k in spots]
        first = route[ks[0]]
        path0 = _points(first["move"]["path"])
        base = np.asarray(unit_access(first, path0), dtype=np.float64)[:2]
        i = entry_start(path0, base)
        moves = [_move(path0[i:], first["move"].get("status", "straight"))]
        moves += [
            _move(_points(route[k]["move"]["path"]), route[k]["move"].get("status", "straight"))
            for k in ks[1:]
        ]
        head = None
        if ks[-1] + 1 < len(route):
            head = _exit_head(_points(route[ks[-1] + 1]["move"]["path"]), base)
        if head is None:
            head = np.vstack([m.path for m in moves])[::-1].copy()
        moves.append(_move(head, "straight"))
        first_zone = len(zone_plans)
        side = str(unit.split(":")[-1])
        for k in ks:
            step = route[k]
            zone = next(z for z in zones_in if z["id"] == step["zone"])
            zone_plans.append(
                ZonePlan(
                    str(zone["id"]),
                    side,
                    np.asarray(zone["center"], dtype=np.float64),
                    tuple(index[a] for a in step["picks"]),
                    float(step.get("arm_m", 0.0)),
                )
            )
        follows = base_follows_m(robot, bool(plan["world"].get("rows")))
        service_s = zones_service_s(path0[i], moves, zone_plans[first_zone:], robot, follows)
        sides.append(
            SidePlan(
                unit,
                side,
                path0[i].copy(),
                tuple(range(first_zone, len(zone_plans))),
                tuple(moves),
                service_s,
                follows,
            )
        )
    unreachable = tuple(
        (index[u["apple"]], str(u["reason"])) for u in plan["unreachable"] if u["apple"] in index
    )
    return TreePlan(
        tree,
        tuple(zone_plans),
        tuple(sides),
        unreachable,
        zones_lower_bound=1 if zone_plans else 0,
        stats=TreeStats(),
    )


def zone_places(plan: Mapping[str, Any]) -> dict[str, tuple[int, int]]:
    """``zone id -> (robot index, step index)`` of every route step."""
    out: dict[str, tuple[int, int]] = {}
    for r, robot in enumerate(plan["robots"]):
        for k, step in enumerate(robot["route"]):
            out.setdefault(str(step["zone"]), (r, k))
    return out
