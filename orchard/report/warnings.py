"""What a plan's figures do not show: shapes the planner takes at face value.

A free-standing tree (a world without rows) is worked from all around, and its
shoulder moves may pass anywhere the wood leaves room. A digitised hedge row given
as one tree is such a tree: its moves then cross the row's line between posts and
wires, which a ground robot working from the aisles cannot do. orchard cannot yet plan
one long tree as a row, so the plan says so (:func:`plan_warnings`) instead of staying
silent.
"""

from __future__ import annotations

import numpy as np

from orchard.plan.results import Plan

ROW_LIKE_LENGTH_M = 4.0  # a free tree at least this long along x ...
ROW_LIKE_RATIO = 3.0  # ... and this many times longer than wide looks like a row


def _crossings(path: np.ndarray, y: float, x_lo: float, x_hi: float) -> bool:
    """The path crosses the line ``y`` somewhere between ``x_lo`` and ``x_hi``."""
    s = path[:, 1] - y
    for k in np.flatnonzero(s[:-1] * s[1:] < 0):
        t = s[k] / (s[k] - s[k + 1])
        x = path[k, 0] + t * (path[k + 1, 0] - path[k, 0])
        if x_lo <= x <= x_hi:
            return True
    return False


def plan_warnings(plan: Plan) -> list[str]:
    """One line per free-standing tree shaped like a row (see the module docstring),
    with how many of its shoulder moves cross its long axis."""
    if plan.world.rows:
        return []
    out = []
    planned = {t.tree: t for t in plan.trees}
    for tree in plan.world.trees:
        if tree.n_apples == 0 or tree.id not in planned:
            continue
        lo, hi = tree.apple_xyz.min(axis=0), tree.apple_xyz.max(axis=0)
        length, width = float(hi[0] - lo[0]), float(hi[1] - lo[1])
        if length < ROW_LIKE_LENGTH_M or length < ROW_LIKE_RATIO * width:
            continue
        y = round(float(np.median(tree.apple_xyz[:, 1])), 3) + 0.0  # (no "-0.00")
        moves = [m for side in planned[tree.id].sides for m in side.moves]
        crossing = sum(_crossings(m.path, y, float(lo[0]), float(hi[0])) for m in moves)
        out.append(
            f"tree {tree.id} is {length:.1f} m long and {width:.1f} m wide, like a row, but "
            f"stands free (the world has no rows): {crossing} of its {len(moves)} shoulder "
            f"moves cross its long axis (y = {y:.2f} m) between its ends; orchard cannot "
            "yet plan one long tree as a row"
        )
    return out
