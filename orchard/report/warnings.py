"""What a plan's figures do not show: shapes the planner takes at face value.

A free-standing tree (a world without rows) is worked from all around, and its
shoulder moves may pass anywhere the wood leaves room. A hedge given whole along x is
planted as a row of its own (:func:`orchard.world.planted.row_of_one`); one that runs
along y, or a tree made free by hand (``single_tree_world``), stays free, and its
moves then cross the row's line between posts and wires, which a ground robot working
from the aisles cannot do. The plan says so (:func:`plan_warnings`) instead of
staying silent.
"""

from __future__ import annotations

import numpy as np

from orchard.plan.results import Plan
from orchard.world.planted import ROW_LIKE_LENGTH_M, ROW_LIKE_RATIO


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
        along = 0 if hi[0] - lo[0] >= hi[1] - lo[1] else 1  # its longer horizontal axis
        length, width = float(hi[along] - lo[along]), float(hi[1 - along] - lo[1 - along])
        if length < ROW_LIKE_LENGTH_M or length < ROW_LIKE_RATIO * width:
            continue
        moves = [m for side in planned[tree.id].sides for m in side.moves]
        line = round(float(np.median(tree.apple_xyz[:, 1 - along])), 3) + 0.0  # (no -0.00)
        crossing = sum(
            _crossings(m.path[:, [1, 0, 2]] if along else m.path, line, lo[along], hi[along])
            for m in moves
        )
        hint = (
            "; rows run along x in orchard: turn the files by 90 degrees to plan it as a row"
            if along
            else ""
        )
        out.append(
            f"tree {tree.id} is {length:.1f} m long and {width:.1f} m wide, like a row, but "
            f"stands free (the world has no rows): {crossing} of its {len(moves)} shoulder "
            f"moves cross its long axis ({'xy'[1 - along]} = {line:.2f} m) between its "
            f"ends{hint}"
        )
    return out
