"""Lift: every zone's shoulder stands at a height the robot's lift reaches, measured
above the ground under it (the plan's ``world.ground`` points, flat at z = 0 when it
gives none; :mod:`orchard.world.ground` defines the surface through them), and so does
every waypoint of every move (a path under the ground, under a tree or above the lift
is a finding: the shoulder rides the lift wherever it goes).

Checked for robots that give ``lift_min_m`` and ``lift_max_m`` (plans written before
those fields have none, and are not checked).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from orchard.plan_reader import plan_ground
from orchard.validate.findings import Finding

LIFT_TOL_M = 1e-6


def check_lift(plan: dict[str, Any]) -> list[Finding]:
    ground = plan_ground(plan)
    centres = {str(z["id"]): z["center"] for z in plan["zones"]}
    findings = []
    for robot in plan["robots"]:
        lo, hi = robot.get("lift_min_m"), robot.get("lift_max_m")
        if lo is None or hi is None:
            continue
        ids = [str(s["zone"]) for s in robot["route"] if str(s["zone"]) in centres]
        if not ids:
            continue
        xyz = np.array([centres[z] for z in ids], dtype=np.float64).reshape(-1, 3)
        h = xyz[:, 2] - ground.heights_m(xyz)
        for zone, height in zip(ids, h, strict=True):
            if not (lo - LIFT_TOL_M <= height <= hi + LIFT_TOL_M):
                findings.append(
                    Finding(
                        "lift",
                        zone,
                        f"shoulder {height:.3f} m above the ground, outside robot "
                        f"{robot['id']}'s lift range {lo:g}-{hi:g} m",
                    )
                )
        for i, step in enumerate(robot["route"]):
            path = np.asarray(step["move"]["path"], dtype=np.float64).reshape(-1, 3)
            h = path[:, 2] - ground.heights_m(path)
            off = np.flatnonzero((h < lo - LIFT_TOL_M) | (h > hi + LIFT_TOL_M))
            if len(off):
                k = int(off[0])
                findings.append(
                    Finding(
                        "lift",
                        f"{robot['id']} step {i} ({step['zone']})",
                        f"the move's waypoint {k} is {h[k]:.3f} m above the ground, outside "
                        f"the lift range {lo:g}-{hi:g} m ({len(off)} of {len(h)} waypoints)",
                    )
                )
    return findings
