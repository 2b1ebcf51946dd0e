"""The shoulder rides on its base: in a world of rows, every zone's centre lies within
half the base's length (``base_length_m / 2``) of the step's base along the rows
(the rows' frame when the plan gives one), and the base stands on an aisle's centre
line (half-way between two rows, or half a row spacing outside the first and last),
give or take a quarter of the row spacing (a tree's side is worked from beside its
own base, which may stand that far off its row's line). Across the rows, the shoulder
works its own side of the rows: no farther past any row line between it and its base
than a quarter of the row spacing (a tree off its line) and ``ACROSS_SLACK_M`` (a
shoulder works just past its tree's row plane), so a base in the aisle across its
tree, or two rows away, is a finding. A free-standing tree (no rows) is worked from
around it and is not checked; nor are plans without ``base_length_m`` or steps without
a ``base``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from orchard.validate.findings import Finding
from orchard.validate.moves import into_row_frame

ALONG_TOL_M = 1e-6
AISLE_TOL_M = 1e-6
ACROSS_SLACK_M = 0.15 + 1e-6  # the planner's ROW_PLANE_SLACK_M, and rounding


def check_base(plan: dict[str, Any]) -> list[Finding]:
    world = plan["world"]
    if not world.get("rows"):
        return []
    into_rows = into_row_frame(world.get("row_frame"))
    centres = {
        str(z["id"]): into_rows(np.asarray(z["center"], dtype=np.float64)[None, :2])[0]
        for z in plan["zones"]
    }
    aisles = aisle_lines(world)
    rows_y = np.sort(np.array([float(r["y_m"]) for r in world["rows"]]))
    tree_y = {  # each tree's plane along its row: its shoulders stay on their side of it
        str(t["id"]): float(into_rows(np.asarray(t["base"], dtype=np.float64)[None, :2])[0][1])
        for t in world.get("tree_list", [])
    }
    zone_tree = {str(z["id"]): str(z.get("tree")) for z in plan["zones"]}
    # a tree's side is worked from the aisle beside its own base, which may stand off
    # its row's line by up to a quarter of the row spacing (as the row rule allows)
    aisle_tol_m = float(world.get("row_spacing_m") or 0.0) / 4.0 + AISLE_TOL_M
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
            base = into_rows(np.asarray(step["base"], dtype=np.float64)[None, :2])[0]
            offset = abs(float(centre[0] - base[0]))
            if offset > half + ALONG_TOL_M:
                findings.append(
                    Finding(
                        "base",
                        f"{robot['id']} step {i} ({step['zone']})",
                        f"shoulder {offset:.3f} m along the rows from its base, more than "
                        f"half the base's length ({half:g} m)",
                    )
                )
            if aisles is not None:
                off = float(np.abs(aisles - base[1]).min())
                if off > aisle_tol_m:
                    findings.append(
                        Finding(
                            "base",
                            f"{robot['id']} step {i} ({step['zone']})",
                            f"base stands {off:.3f} m from the nearest aisle's centre line",
                        )
                    )
                lo, hi = sorted((float(centre[1]), float(base[1])))
                between = rows_y[(rows_y > lo) & (rows_y < hi)]  # row lines base -> centre
                past = float(np.abs(between - centre[1]).max()) if len(between) else 0.0
                plane = tree_y.get(zone_tree.get(str(step["zone"]), ""))
                beyond = (  # past its own tree's plane, on the far side from the base
                    abs(float(centre[1]) - plane)
                    if plane is not None and (centre[1] - plane) * (base[1] - plane) < 0
                    else 0.0
                )
                if past > aisle_tol_m + ACROSS_SLACK_M or beyond > ACROSS_SLACK_M:
                    past = max(past, beyond)
                    findings.append(
                        Finding(
                            "base",
                            f"{robot['id']} step {i} ({step['zone']})",
                            f"shoulder {past:.3f} m past a row's line (or its tree's plane) "
                            "from its base's aisle "
                            f"({len(between)} row(s) between them)",
                        )
                    )
    return findings


def aisle_lines(world: dict[str, Any]) -> np.ndarray | None:
    """The aisles' centre lines (y in the rows' frame), or None when the plan does not
    give the row spacing."""
    spacing = world.get("row_spacing_m")
    if not spacing:
        return None
    ys = np.sort(np.array([float(r["y_m"]) for r in world["rows"]]))
    half = float(spacing) / 2.0
    return np.r_[ys[0] - half, (ys[1:] + ys[:-1]) / 2.0, ys[-1] + half]
