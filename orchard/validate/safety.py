"""Inter-robot safety: no two robots work closer than the safety distance at once."""

from __future__ import annotations

from typing import Any

import numpy as np

from orchard.validate.findings import Finding


def _work_intervals(plan: dict[str, Any]) -> list[tuple[float, float, int, np.ndarray, str]]:
    centers = {z["id"]: np.asarray(z["center"], dtype=float) for z in plan["zones"]}
    out = []
    for r, robot in enumerate(plan["robots"]):
        for i, step in enumerate(robot["route"]):
            begin = float(step["start_s"]) + float(step["move"]["time_s"])
            end = float(step["end_s"])
            center = centers.get(step["zone"], np.zeros(3))
            spots = [center[:2]]
            if "base" in step:
                spots.append(np.asarray(step["base"], dtype=float)[:2])
            out.append((begin, end, r, np.array(spots), f"{robot['id']} step {i} ({step['zone']})"))
    out.sort(key=lambda item: (item[0], item[1], item[2]))
    return out


def check_safety(plan: dict[str, Any]) -> list[Finding]:
    """Sweep over time; while two robots work at once, their shoulders (and bases, when
    the plan states them) must stay at least the larger safety distance apart."""
    robots = plan["robots"]
    if len(robots) < 2:
        return []
    safety = [float(r.get("safety_distance_m", 0.0)) for r in robots]
    findings: list[Finding] = []
    active: list[tuple[float, float, int, np.ndarray, str]] = []
    for item in _work_intervals(plan):
        begin, end, r, spots, where = item
        active = [a for a in active if a[1] > begin + 1e-9]
        for other in active:
            if other[2] == r:
                continue
            limit = max(safety[r], safety[other[2]])
            n = min(len(spots), len(other[3]))
            gap = float(np.linalg.norm(spots[:n] - other[3][:n], axis=1).min())
            if gap < limit - 1e-9:
                findings.append(
                    Finding(
                        "safety",
                        where,
                        f"{gap:.2f} m from {other[4]} while both work (limit {limit} m)",
                    )
                )
        active.append(item)
    return findings
