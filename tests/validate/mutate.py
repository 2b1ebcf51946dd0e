"""Consistent edits of a plan dict: change one thing, keep every other rule intact."""

from __future__ import annotations

from typing import Any

import numpy as np

Plan = dict[str, Any]


def polyline_m(path: list[list[float]]) -> float:
    p = np.asarray(path, dtype=float)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def delay(plan: Plan, robot: int, step: int, dt_s: float) -> None:
    """Step ``step`` of robot ``robot`` ends ``dt_s`` later; its later steps move with it."""
    route = plan["robots"][robot]["route"]
    route[step]["end_s"] += dt_s
    for later in route[step + 1 :]:
        later["start_s"] += dt_s
        later["end_s"] += dt_s
    plan["robots"][robot]["finish_s"] = route[-1]["end_s"]
    plan["metrics"]["makespan_s"] = max(r["finish_s"] for r in plan["robots"])


def set_path(plan: Plan, robot: int, step: int, path: list[list[float]], *, drive: bool) -> None:
    """Give a step a new move path; the extra length is driven (``drive``) or made by the
    shoulder, and the move's length, parts, time and the step times follow."""
    r = plan["robots"][robot]
    move = r["route"][step]["move"]
    extra_m = polyline_m(path) - float(move["length_m"])
    speed = r["drive_speed_m_s"] if drive else r["shoulder_speed_m_s"]
    move["path"] = path
    move["length_m"] = polyline_m(path)
    move["drive_m" if drive else "shoulder_m"] += extra_m
    move["time_s"] += extra_m / speed
    delay(plan, robot, step, extra_m / speed)


def arm_m(centre: np.ndarray, picks: list[np.ndarray]) -> float:
    pts = np.vstack([centre, *picks, centre])
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def move_centre(plan: Plan, zone_id: str, centre: np.ndarray) -> None:
    """Put a zone's centre elsewhere; the moves into and out of it and the times follow."""
    xyz = {a["id"]: np.asarray(a["xyz"], dtype=float) for a in plan["apples"]}
    zone = next(z for z in plan["zones"] if z["id"] == zone_id)
    old = np.asarray(zone["center"], dtype=float)
    zone["center"] = [float(v) for v in centre]
    for r, robot in enumerate(plan["robots"]):
        for i, step in enumerate(robot["route"]):
            if step["zone"] != zone_id:
                continue
            picks = [xyz[a] for a in step["picks"]]
            extra_arm_m = arm_m(centre, picks) - arm_m(old, picks)
            step["arm_m"] += extra_arm_m
            delay(plan, r, i, extra_arm_m / robot["arm_speed_m_s"])
            set_path(plan, r, i, [*step["move"]["path"][:-1], zone["center"]], drive=False)
            if i + 1 < len(robot["route"]):
                out = robot["route"][i + 1]["move"]["path"]
                set_path(plan, r, i + 1, [zone["center"], *out[1:]], drive=False)


def move_apple(plan: Plan, apple_id: str, xyz: np.ndarray) -> None:
    """Put a picked apple elsewhere; the arm path and the times of its step follow."""
    apple = next(a for a in plan["apples"] if a["id"] == apple_id)
    centres = {z["id"]: np.asarray(z["center"], dtype=float) for z in plan["zones"]}
    for r, robot in enumerate(plan["robots"]):
        for i, step in enumerate(robot["route"]):
            if apple_id not in step["picks"]:
                continue
            xyz_of = {a["id"]: np.asarray(a["xyz"], dtype=float) for a in plan["apples"]}
            before = arm_m(centres[step["zone"]], [xyz_of[a] for a in step["picks"]])
            xyz_of[apple_id] = np.asarray(xyz, dtype=float)
            after = arm_m(centres[step["zone"]], [xyz_of[a] for a in step["picks"]])
            step["arm_m"] += after - before
            delay(plan, r, i, max(0.0, after - before) / robot["arm_speed_m_s"])
    apple["xyz"] = [float(v) for v in xyz]
