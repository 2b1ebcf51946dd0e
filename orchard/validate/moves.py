"""Moves: where they start and end, their length, collisions and row crossings."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from orchard.validate.findings import Finding
from orchard.validate.queries import Later, Pending, QueryBook

POS_TOL_M = 1e-6


def _polyline_m(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0


def _segment_hit(where: str, k: int, a: np.ndarray, b: np.ndarray, hit: bool) -> Finding | None:
    return Finding("collision", where, f"segment {k} {a} -> {b} hits wood") if hit else None


def _waypoint_inside(p: np.ndarray, inside: bool) -> Finding | None:
    return Finding("collision", "waypoint", f"{p.tolist()} lies inside wood") if inside else None


def check_moves(plan: dict[str, Any], book: QueryBook) -> list[Pending]:
    """Each move's start, end and length; its shoulder sweeps and waypoints are asked
    of ``book`` (findings once answered, :func:`orchard.validate.queries.resolve`)."""
    findings: list[Pending] = []
    centers = {z["id"]: np.asarray(z["center"], dtype=float) for z in plan["zones"]}
    waypoints: list[np.ndarray] = []
    for robot in plan["robots"]:
        radius = float(robot["shoulder_radius_m"])
        here = np.asarray(robot["depot"], dtype=float)
        for i, step in enumerate(robot["route"]):
            where = f"{robot['id']} step {i} ({step['zone']})"
            path = np.asarray(step["move"]["path"], dtype=float).reshape(-1, 3)
            if len(path) == 0 or not np.all(np.isfinite(path)):
                findings.append(Finding("move", where, "path is empty or not finite"))
                continue
            if np.linalg.norm(path[0] - here) > POS_TOL_M:
                findings.append(Finding("move", where, "does not start at the shoulder position"))
            target = centers.get(step["zone"])
            if target is not None and np.linalg.norm(path[-1] - target) > POS_TOL_M:
                findings.append(Finding("move", where, "does not end at the zone centre"))
            length = _polyline_m(path)
            stated = float(step["move"]["length_m"])
            if abs(length - stated) > 1e-6 * max(1.0, length):
                findings.append(
                    Finding("move", where, f"length_m {stated:.6f} but path is {length:.6f} m")
                )
            for k in range(len(path) - 1):
                a, b = path[k], path[k + 1]
                index = book.ask_hit(a, b, radius)
                findings.append(Later("hit", index, partial(_segment_hit, where, k, a, b)))
            waypoints.append(path)
            here = path[-1] if target is None else target
    for p in np.vstack(waypoints) if waypoints else []:
        findings.append(Later("inside", book.ask_inside(p), partial(_waypoint_inside, p)))
    return findings


def into_row_frame(frame: dict[str, Any] | None) -> Callable[[np.ndarray], np.ndarray]:
    """Points ``(n, 2+)`` of the plan in the frame its rows are given in: the plan's own
    axes, or for ``row_frame`` (rows not along x) the axes turned by ``heading_deg``
    about ``origin_xy``."""
    if frame is None:
        return lambda p: p
    a = math.radians(float(frame["heading_deg"]))
    c, s = math.cos(a), math.sin(a)
    ox, oy = (float(v) for v in frame["origin_xy"][:2])

    def turn(p: np.ndarray) -> np.ndarray:
        q = np.array(p, dtype=float)
        dx, dy = p[:, 0] - ox, p[:, 1] - oy
        q[:, 0], q[:, 1] = c * dx + s * dy, c * dy - s * dx
        return q

    return turn


def check_rows(plan: dict[str, Any]) -> list[Finding]:
    """No move crosses a tree row except inside the cell of the tree it leaves or enters
    (a tree of the row: within a quarter of the row spacing of its line; a row's only
    tree, in a world without a tree spacing, owns the whole row). Rows given in a
    ``row_frame`` are checked there."""
    world = plan["world"]
    rows = world.get("rows", [])
    if not rows:
        return []
    half = float(world.get("tree_spacing_m", 0.0)) / 2.0
    tree_of_zone = {z["id"]: z["tree"] for z in plan["zones"]}
    into_rows = into_row_frame(world.get("row_frame"))
    base = {
        t["id"]: into_rows(np.asarray(t["base"], dtype=float).reshape(1, -1))[0]
        for t in world.get("tree_list", [])
    }
    # a tree of a row stands within a quarter of the row spacing of its line, as a
    # planted row's trees do
    near_line = max(float(world.get("row_spacing_m", 0.0)) / 4.0, 1e-6)
    members = {
        int(r["index"]): {t for t, b in base.items() if abs(b[1] - float(r["y_m"])) <= near_line}
        for r in rows
    }
    findings: list[Finding] = []
    for robot in plan["robots"]:
        previous_tree: str | None = None
        for i, step in enumerate(robot["route"]):
            tree = tree_of_zone.get(step["zone"])
            path = into_rows(np.asarray(step["move"]["path"], dtype=float).reshape(-1, 3))
            for row in rows:
                y = float(row["y_m"])
                lo, hi = float(row["x_start_m"]) - half, float(row["x_end_m"]) + half
                own = members[int(row["index"])]
                s = path[:, 1] - y
                s = np.where(s == 0.0, 1e-12, s)  # a waypoint on the line counts as north
                for k in np.flatnonzero(s[:-1] * s[1:] < 0):
                    t = s[k] / (s[k] - s[k + 1])
                    x = float(path[k, 0] + t * (path[k + 1, 0] - path[k, 0]))
                    if not lo <= x <= hi:
                        continue
                    # inside the cell of a tree of this row that the move leaves or
                    # enters; with no tree spacing (hedges given whole) a row's only
                    # tree's cell is the whole row
                    ok = any(
                        t_id in own
                        and (abs(x - base[t_id][0]) <= half or (half <= 0.0 and len(own) == 1))
                        for t_id in (previous_tree, tree)
                        if t_id is not None
                    )
                    if not ok:
                        findings.append(
                            Finding(
                                "row",
                                f"{robot['id']} step {i} ({step['zone']})",
                                f"crosses row {row['index']} at x={x:.3f} m",
                            )
                        )
            previous_tree = tree
    return findings
