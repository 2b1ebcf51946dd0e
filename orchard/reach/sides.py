"""Tree sides: which apples are worked from which aisle, and the space a shoulder may use.

In a row, apples south of the row line are harvested from the aisle south of
the row and the others from the aisle north of it; each side is a unit of
work that starts and ends at an access point in its aisle, in front of the
tree. A free-standing tree (no rows) is one unit reached from a point just
south of its canopy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchard.fleet.robot import Robot
from orchard.world.tree import Tree

FREE_TREE_STANDOFF_M = 1.0
CARRY_HEIGHT_M = 1.2
ROW_PLANE_SLACK_M = 0.15


@dataclass(frozen=True, eq=False)
class Side:
    name: str  # "south", "north" or "all"
    apples: np.ndarray  # apple indices of the tree
    access_xyz: np.ndarray  # (3,)
    lo: np.ndarray  # (3,) box the shoulder stays in while working this side
    hi: np.ndarray
    row_y_m: float = float("nan")  # the row line (nan: a free tree); shoulders stay on its side


@dataclass(frozen=True)
class Layout:
    """The little a tree stage needs to know about the world around a tree."""

    row_spacing_m: float = 0.0  # 0: the tree stands free
    tree_spacing_m: float = 0.0


def carry_height_m(robot: Robot) -> float:
    """The shoulder height while the base drives: one height for the whole world, so
    that drives between trees are level and cost drive time only."""
    return float(np.clip(CARRY_HEIGHT_M, robot.lift_min_m, robot.lift_max_m))


def tree_sides(tree: Tree, layout: Layout, robot: Robot, margin_m: float) -> list[Side]:
    """The sides of ``tree`` with apples on them, south before north."""
    box = tree.bounds()
    z_lo = max(robot.lift_min_m, robot.swept_radius_m)
    z_hi = robot.lift_max_m
    if layout.row_spacing_m <= 0 or tree.row < 0:
        apples = np.arange(tree.n_apples)
        access = np.array(
            [
                float(tree.base_xyz[0]),
                float(box[0, 1]) - FREE_TREE_STANDOFF_M,
                carry_height_m(robot),
            ]
        )
        lo = np.minimum(box[0], access) - margin_m
        hi = np.maximum(box[1], access) + margin_m
        lo[2], hi[2] = z_lo, z_hi
        return [Side("all", apples, access, lo, hi)]
    row_y = float(tree.base_xyz[1])
    half_row = layout.row_spacing_m / 2.0
    x = float(tree.base_xyz[0])
    if layout.tree_spacing_m > 0:
        half_cell = layout.tree_spacing_m / 2.0
    else:  # a row of one tree (a hedge given whole): its cell is its own length
        reach = np.abs(tree.apple_xyz[:, 0] - x).max() if tree.n_apples else 0.0
        half_cell = max(0.5, float(reach) + margin_m)
    sides = []
    south = tree.apple_xyz[:, 1] < row_y
    for name, mask, aisle_y in (
        ("south", south, row_y - half_row),
        ("north", ~south, row_y + half_row),
    ):
        apples = np.flatnonzero(mask)
        if len(apples) == 0:
            continue
        access = np.array([x, aisle_y, carry_height_m(robot)])
        # The shoulder works its own side: from the aisle to just past the row line.
        y_lo = row_y - half_row if name == "south" else row_y - ROW_PLANE_SLACK_M
        y_hi = row_y + ROW_PLANE_SLACK_M if name == "south" else row_y + half_row
        lo = np.array([x - half_cell, y_lo, z_lo])
        hi = np.array([x + half_cell, y_hi, z_hi])
        sides.append(Side(name, apples, access, lo, hi, row_y))
    return sides
