"""Timing: steps in order, no step faster than its move, setup and picks allow."""

from __future__ import annotations

from typing import Any

import numpy as np

from orchard.validate.findings import Finding

TIME_TOL_S = 1e-6


def arm_path_m(center: np.ndarray, picks: list[np.ndarray]) -> float:
    """Arm tip path: from the shoulder through the apples in pick order and back."""
    if not picks:
        return 0.0
    pts = np.vstack([center, *picks, center])
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def check_timing(plan: dict[str, Any]) -> list[Finding]:
    findings: list[Finding] = []
    xyz = {a["id"]: np.asarray(a["xyz"], dtype=float) for a in plan["apples"]}
    centers = {z["id"]: np.asarray(z["center"], dtype=float) for z in plan["zones"]}
    finishes = []
    start_s = float(plan["parent"]["at_s"]) if "parent" in plan else 0.0  # a continuation
    for robot in plan["robots"]:
        v_max = max(float(robot["shoulder_speed_m_s"]), float(robot["drive_speed_m_s"]))
        arm_speed = float(robot["arm_speed_m_s"])
        pick_s = float(robot["pick_s"])
        setup_s = float(robot.get("setup_s", 0.0))  # per zone; older plans have none
        previous_end = start_s
        for i, step in enumerate(robot["route"]):
            where = f"{robot['id']} step {i} ({step['zone']})"
            start, end = float(step["start_s"]), float(step["end_s"])
            move = step["move"]
            move_s = float(move["time_s"])
            if start < previous_end - TIME_TOL_S:
                findings.append(
                    Finding("timing", where, f"starts at {start:.3f} s before {previous_end:.3f} s")
                )
            fastest = float(move["length_m"]) / v_max
            if "drive_m" in move and "shoulder_m" in move:
                fastest = max(
                    fastest,
                    float(move["drive_m"]) / float(robot["drive_speed_m_s"])
                    + float(move["shoulder_m"]) / float(robot["shoulder_speed_m_s"]),
                )
            if move_s < fastest - TIME_TOL_S:
                findings.append(
                    Finding("timing", where, f"move takes {move_s:.3f} s, needs {fastest:.3f} s")
                )
            center = centers.get(step["zone"], np.zeros(3))
            picks = [xyz[a] for a in step["picks"] if a in xyz]
            need = move_s + setup_s + arm_path_m(center, picks) / arm_speed + len(picks) * pick_s
            if end - start < need - TIME_TOL_S:
                findings.append(
                    Finding("timing", where, f"lasts {end - start:.3f} s, needs {need:.3f} s")
                )
            previous_end = end
        finish = float(robot["finish_s"])
        if abs(finish - previous_end) > TIME_TOL_S:
            findings.append(
                Finding(
                    "timing", robot["id"], f"finish_s {finish} but last step ends {previous_end}"
                )
            )
        finishes.append(finish)
    makespan = float(plan["metrics"]["makespan_s"])
    if abs(makespan - max(finishes, default=0.0)) > TIME_TOL_S:
        findings.append(Finding("metrics", "makespan_s", f"{makespan} is not the largest finish_s"))
    return findings
