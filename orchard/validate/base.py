"""The shoulder rides on its base: in a world of rows, every zone's centre lies within
half the base's length (``base_length_m / 2``) of the step's base along the rows
(the rows' frame when the plan gives one). A free-standing tree (no rows) is worked
from around it and is not checked; nor are plans without ``base_length_m`` or steps
without a ``base``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from orchard.validate.findings import Finding

ALONG_TOL_M = 1e-6


def check_base(plan: dict[str, Any]) -> list[Finding]:
    world = plan["world"]
    if not world.get("rows"):
        return []
    frame = world.get("row_frame")
    a = math.radians(float(frame["heading_deg"])) if frame else 0.0
    along = np.array([math.cos(a), math.sin(a)])
    centres = {str(z["id"]): np.asarray(z["center"], dtype=np.float64) for z in plan["zones"]}
    findings = []
    for robot in plan["robots"]:
        length = robot.get("base_length_m")
        if length is None:
            continue
        half = float(length) / 2.0
        for i, step in enumerate(robot["route"]):
            centre = centres.get(str(step["zone"]))
            if centre is None or "base" not in step:
                continue
            offset = abs(
                float((centre[:2] - np.asarray(step["base"], dtype=np.float64)[:2]) @ along)
            )
            if offset > half + ALONG_TOL_M:
                findings.append(
                    Finding(
                        "base",
                        f"{robot['id']} step {i} ({step['zone']})",
                        f"shoulder {offset:.3f} m along the rows from its base, more than "
                        f"half the base's length ({half:g} m)",
                    )
                )
    return findings
