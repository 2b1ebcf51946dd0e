"""Synthetic plan dicts (the plan.json fields) made from a real World, for the picture tests.

Zones are boxes of a grid on each side of each tree, routes split the tree sides
of the aisles into contiguous runs per robot, every fourth in-tree move is a
kinked "detour" and every seventh unit starts after a wait. The plan is not
optimal and need not be valid; it has the fields and shapes a real plan has.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from orchard.world import World

SHOULDER_SPEED = 0.3
DRIVE_SPEED = 1.0
ARM_SPEED = 0.5
PICK_S = 3.5
LIFT_Z = 1.0


def _r(v: float) -> float:
    return round(float(v), 9)


def _xyz(p: np.ndarray) -> list[float]:
    return [_r(v) for v in np.asarray(p).reshape(-1)]


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def _zones(world: World, box_m: float) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    zones, unreachable = [], []
    for tree in world.trees:
        rel = tree.apple_xyz - tree.base_xyz
        side = np.where(rel[:, 1] < 0, 0, 1)
        key = np.column_stack([side, np.floor(rel[:, 2] / box_m), np.floor(rel[:, 0] / box_m)])
        groups: dict[tuple[int, ...], list[int]] = {}
        for i, k in enumerate(key.astype(int)):
            groups.setdefault(tuple(k), []).append(i)
        for k, members in enumerate(groups[g] for g in sorted(groups)):
            if len(members) == 1 and len(unreachable) < 3:
                unreachable.append(
                    {"apple": f"{tree.id}-a{members[0]}", "tree": tree.id, "reason": "test"}
                )
                continue
            pts = tree.apple_xyz[members]
            s = "south" if pts[0, 1] < tree.base_xyz[1] else "north"
            zones.append(
                {
                    "id": f"{tree.id}-z{k}",
                    "tree": tree.id,
                    "side": s,
                    "center": _xyz(pts.mean(axis=0)),
                    "apples": [f"{tree.id}-a{i}" for i in members],
                }
            )
    return zones, unreachable


def _aisle_path(a: np.ndarray, b: np.ndarray, west_x: float) -> np.ndarray:
    """Drive from aisle point a to b: along the aisle, or via the west headland."""
    if abs(a[1] - b[1]) < 1e-9:
        return np.array([a, b])
    return np.array([a, [west_x, a[1], LIFT_Z], [west_x, b[1], LIFT_Z], b])


def synthetic_plan(world: World, n_robots: int = 2, box_m: float = 0.9) -> dict[str, Any]:
    """A plan dict for ``world`` worked by ``n_robots`` robots."""
    zones, unreachable = _zones(world, box_m)
    by_id = {z["id"]: z for z in zones}
    apple_xyz = {f"{t.id}-a{i}": t.apple_xyz[i] for t in world.trees for i in range(t.n_apples)}
    half = world.row_spacing_m / 2 if world.rows else 1.2
    west_x = (min(r.x_start_m for r in world.rows) if world.rows else 0.0) - world.headland_m / 2
    units: dict[tuple[float, float, str], list[str]] = {}
    for z in zones:
        tree = world.tree(z["tree"])
        y = tree.base_xyz[1] + (-half if z["side"] == "south" else half)
        units.setdefault((round(y, 6), float(tree.base_xyz[0]), z["tree"] + ":" + z["side"]), [])
        units[(round(y, 6), float(tree.base_xyz[0]), z["tree"] + ":" + z["side"])].append(z["id"])
    order = sorted(units)
    chunks = np.array_split(np.arange(len(order)), n_robots)
    robots = []
    for r, chunk in enumerate(chunks):
        first = order[chunk[0]] if len(chunk) else (0.0, 0.0, "")
        depot = np.array([west_x, first[0], LIFT_Z])
        here, base, clock, steps = depot, depot, 0.0, []
        for n, u in enumerate(chunk):
            y, x, unit = order[u]
            access = np.array([x, y, LIFT_Z])
            if n % 7 == 3:
                clock += 12.0  # a wait
            for k, zid in enumerate(units[order[u]]):
                centre = np.asarray(by_id[zid]["center"])
                if k == 0:
                    drive = _aisle_path(base, access, west_x)
                    path = np.vstack([here, drive, centre])
                    drive_m, shoulder_m = _length(drive), _length(path) - _length(drive)
                    status = "drive"
                elif k % 4 == 3:
                    kink = (here + centre) / 2 + np.array([0.0, np.sign(y - centre[1]) * 0.25, 0.1])
                    path = np.array([here, kink, centre])
                    drive_m, shoulder_m, status = 0.0, _length(path), "detour"
                else:
                    path = np.array([here, centre])
                    drive_m, shoulder_m, status = 0.0, _length(path), "straight"
                picks = by_id[zid]["apples"]
                arm_m = 2 * sum(float(np.linalg.norm(apple_xyz[a] - centre)) for a in picks)
                move_s = shoulder_m / SHOULDER_SPEED + drive_m / DRIVE_SPEED
                end = clock + move_s + arm_m / ARM_SPEED + PICK_S * len(picks)
                steps.append(
                    {
                        "zone": zid,
                        "unit": unit,
                        "base": _xyz(access[:2]),
                        "move": {
                            "path": [_xyz(p) for p in path],
                            "length_m": _r(_length(path)),
                            "time_s": _r(move_s),
                            "shoulder_m": _r(shoulder_m),
                            "drive_m": _r(drive_m),
                            "status": status,
                        },
                        "picks": list(picks),
                        "arm_m": _r(arm_m),
                        "start_s": _r(clock),
                        "end_s": _r(end),
                    }
                )
                here, clock = centre, end
            base = access
        robots.append(
            {
                "id": f"r{r}",
                "model": "test-robot",
                "depot": _xyz(depot),
                "shoulder_radius_m": 0.09,
                "shoulder_speed_m_s": SHOULDER_SPEED,
                "drive_speed_m_s": DRIVE_SPEED,
                "route": steps,
                "finish_s": _r(clock),
            }
        )
    makespan = max(r["finish_s"] for r in robots)
    work = sum(s["end_s"] - s["start_s"] - s["move"]["time_s"] for r in robots for s in r["route"])
    return {
        "format": "orchard-plan/1",
        "world": {
            "name": world.name,
            "trees": len(world.trees),
            "apples": world.n_apples,
            "rows": [
                {"index": w.index, "y_m": w.y_m, "x_start_m": w.x_start_m, "x_end_m": w.x_end_m}
                for w in world.rows
            ],
            "row_spacing_m": world.row_spacing_m,
            "tree_spacing_m": world.tree_spacing_m,
            "headland_m": world.headland_m,
            "tree_list": [{"id": t.id, "base": _xyz(t.base_xyz)} for t in world.trees],
        },
        "beta_m": 1.7,
        "obstacles": "obstacles.ply",
        "apples": [
            {"id": a, "tree": a.split("-")[0], "xyz": _xyz(p)} for a, p in apple_xyz.items()
        ],
        "zones": zones,
        "robots": robots,
        "unreachable": unreachable,
        "metrics": {
            "zones": len(zones),
            "zones_lower_bound": len(zones) // 2,
            "shoulder_moves": sum(len(r["route"]) for r in robots),
            "makespan_s": makespan,
            "makespan_lower_bound_s": _r(work / n_robots),
        },
    }


def grid_world(n_rows: int, per_row: int, apples: int = 12, seed: int = 0) -> World:
    """Stick trees (a trunk and two branches) in rows 3.5 m apart, 1 m apart in the row."""
    from orchard.world import Row, Tree

    rng = np.random.default_rng(seed)
    trees, rows = [], []
    for r in range(n_rows):
        ids = []
        for j in range(per_row):
            base = np.array([float(j), 3.5 * r, 0.0])
            tid = f"t{r * per_row + j}"
            ids.append(tid)
            p0 = base + [[0, 0, 0], [0, 0, 1.0], [0, 0, 1.8]]
            p1 = base + [[0, 0, 2.8], [0.4, 0.3, 1.5], [-0.4, -0.3, 2.2]]
            fruit = base + rng.uniform([-0.4, -0.4, 0.6], [0.4, 0.4, 2.6], size=(apples, 3))
            trees.append(Tree(tid, base, fruit, 0.04, p0, p1, np.array([0.05, 0.02, 0.02]), row=r))
        rows.append(Row(r, 3.5 * r, 0.0, float(per_row - 1), tuple(ids)))
    return World("grid", tuple(trees), tuple(rows), 3.5, 1.0, 5.0)
