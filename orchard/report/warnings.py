"""What a plan's figures do not show: shapes the planner takes at face value.

A free-standing tree (a world without rows) is worked from all around, and its
shoulder moves may pass anywhere the wood leaves room. A hedge given whole along x is
planted as a row of its own (:func:`orchard.world.given.row_of_one`); one that runs
along y, or a tree made free by hand (``single_tree_world``), stays free, and its
moves then cross the row's line between posts and wires, which a ground robot working
from the aisles cannot do. So does a hedge whose line runs at an angle to x (a scan in
map coordinates). The plan says so (:func:`plan_warnings`) instead of
staying silent.
"""

from __future__ import annotations

import numpy as np

from orchard.plan.results import Plan
from orchard.world.frame import RowFrame
from orchard.world.row_shape import apple_line, line_along_x, line_is_a_row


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
        if tree.id not in planned or tree.n_apples == 0:
            continue
        angle, length, width = apple_line(tree)
        if not line_is_a_row(length, width):
            continue
        along = RowFrame(angle)  # the frame in which its line runs along x
        xy = along.to_frame(tree.apple_xyz[:, :2])
        lo, hi = xy[:, 0].min(), xy[:, 0].max()
        line = float(np.median(xy[:, 1]))
        moves = [m for side in planned[tree.id].sides for m in side.moves]
        crossing = sum(_crossings(along.to_frame(m.path[:, :2]), line, lo, hi) for m in moves)
        hint = (
            f"; its apples lie along a line {angle:.1f} degrees from the x axis: rotate the "
            f"files by {-angle:.1f} degrees about z to plan it as a row"
            if not line_along_x(angle, length)
            else ""
        )
        out.append(
            f"tree {tree.id} is {length:.1f} m long and {width:.1f} m wide, like a row, but "
            f"stands free (the world has no rows): {crossing} of its {len(moves)} shoulder "
            f"moves cross its long axis between its ends{hint}"
        )
    return out
