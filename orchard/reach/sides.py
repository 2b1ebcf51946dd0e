"""Tree sides: which apples are worked from which aisle, and the space a shoulder may use.

In a row, apples south of the row line are harvested from the aisle south of
the row and the others from the aisle north of it; each side is a unit of
work that starts and ends at an access point in its aisle, in front of the
tree. A free-standing tree (no rows) is one unit reached from a point just
south of its canopy.

Heights are above the ground under the shoulder (:mod:`orchard.world.ground`): the
lift range bounds ``z - ground(x, y)``, and access points stand at carry height above
the ground. On flat ground a side's box is that range; on a slope the box spans the
range over the box's lowest and highest ground, and :func:`in_lift` tells which of its
points the lift reaches.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from orchard.fleet.robot import Robot
from orchard.world.ground import FLAT, Ground
from orchard.world.tree import ROW_LINE_TOL_M, Tree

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
    ground: Ground = FLAT
    lift_m: tuple[float, float] = (-np.inf, np.inf)  # shoulder heights above the ground

    def lift_band_m(self, near_xy: np.ndarray, half_m: float) -> tuple[float, float]:
        """Heights (z) the lift reaches everywhere in the part of the side's box within
        ``half_m`` of ``near_xy`` seen from above: the box's on flat ground, narrower on
        a slope. The paper's zoning, which clips a zone's height, keeps to the band
        around each zone."""
        if self.ground.is_flat:
            return float(self.lo[2]), float(self.hi[2])
        c = np.asarray(near_xy, dtype=np.float64)[:2]
        lo = np.maximum(self.lo[:2], c - half_m)
        hi = np.maximum(lo, np.minimum(self.hi[:2], c + half_m))
        g_lo, g_hi = self.ground.span_m(lo, hi)
        return g_hi + self.lift_m[0], max(g_hi + self.lift_m[0], g_lo + self.lift_m[1])


def in_lift(side: Side, xyz: np.ndarray) -> np.ndarray:
    """Mask of points whose height above the ground lies in the side's lift range
    (all, on flat ground: there the box is the range)."""
    p = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    if side.ground.is_flat:
        return np.ones(len(p), dtype=bool)
    h = p[:, 2] - side.ground.heights_m(p)
    return (h >= side.lift_m[0]) & (h <= side.lift_m[1])


@dataclass(frozen=True)
class Layout:
    """The little a tree stage needs to know about the world around a tree."""

    row_spacing_m: float = 0.0  # 0: the tree stands free
    tree_spacing_m: float = 0.0
    ground: Ground = FLAT  # in the frame the tree is planned in
    # every row's line (y) by row index, south to north; () : none known (the aisles lie
    # half the row spacing from each tree's base)
    row_lines_m: tuple[float, ...] = ()

    def half_aisles_m(self, row: int) -> tuple[float, float]:
        """How far south and north of row ``row``'s line its aisles' lines lie: half the
        gap to the neighbouring row (half the row spacing where the gap is the spacing,
        within ``ROW_LINE_TOL_M``), half the row spacing outside the first and last."""
        half = self.row_spacing_m / 2.0
        ys = self.row_lines_m

        def half_gap(a: int, b: int) -> float:
            gap = ys[b] - ys[a]
            return half if abs(gap - self.row_spacing_m) <= ROW_LINE_TOL_M else gap / 2.0

        south = half_gap(row - 1, row) if 0 < row < len(ys) else half
        north = half_gap(row, row + 1) if row < len(ys) - 1 else half
        return south, north


def carry_height_m(robot: Robot) -> float:
    """The shoulder height while the base drives: one height for the whole world, so
    that drives between trees are level and cost drive time only."""
    return float(np.clip(CARRY_HEIGHT_M, robot.lift_min_m, robot.lift_max_m))


def fit_box_z(side: Side) -> Side:
    """``side`` with its box's z spanning its lift range over the ground under the box
    (on flat ground, the side as it is)."""
    if side.ground.is_flat:
        return side
    g_lo, g_hi = side.ground.span_m(side.lo, side.hi)
    lo, hi = side.lo.copy(), side.hi.copy()
    lo[2], hi[2] = g_lo + side.lift_m[0], g_hi + side.lift_m[1]
    return replace(side, lo=lo, hi=hi)


def _on_ground(side: Side) -> Side:
    """A new side stood on the ground: its box fitted, its access point at carry height
    above the ground under it."""
    if side.ground.is_flat:
        return side
    access = side.access_xyz.copy()
    access[2] += side.ground.height_m(access)
    return replace(fit_box_z(side), access_xyz=access)


def tree_sides(tree: Tree, layout: Layout, robot: Robot, margin_m: float) -> list[Side]:
    """The sides of ``tree`` with apples on them, south before north."""
    box = tree.bounds()
    z_lo = max(robot.lift_min_m, robot.swept_radius_m)
    z_hi = robot.lift_max_m
    lift = (z_lo, z_hi)
    ground = layout.ground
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
        return [_on_ground(Side("all", apples, access, lo, hi, ground=ground, lift_m=lift))]
    row_y = float(tree.base_xyz[1])
    half_south, half_north = layout.half_aisles_m(tree.row)
    # the aisles' lines are the row's, whatever the tree's own offset from its row's line
    # (a staggered or irregular planting): the base drives on them, clear of both rows
    line = layout.row_lines_m[tree.row] if tree.row < len(layout.row_lines_m) else row_y
    south_y, north_y = line - half_south, line + half_north
    x = float(tree.base_xyz[0])
    if layout.tree_spacing_m > 0:
        half_cell = layout.tree_spacing_m / 2.0
    else:  # a row of one tree (a hedge given whole): its cell is its own length
        reach = np.abs(tree.apple_xyz[:, 0] - x).max() if tree.n_apples else 0.0
        half_cell = max(0.5, float(reach) + margin_m)
    sides = []
    south = tree.apple_xyz[:, 1] < row_y
    for name, mask, aisle_y in (("south", south, south_y), ("north", ~south, north_y)):
        apples = np.flatnonzero(mask)
        if len(apples) == 0:
            continue
        access = np.array([x, aisle_y, carry_height_m(robot)])
        # The shoulder works its own side: from the aisle to just past the row line.
        y_lo = south_y if name == "south" else row_y - ROW_PLANE_SLACK_M
        y_hi = row_y + ROW_PLANE_SLACK_M if name == "south" else north_y
        lo = np.array([x - half_cell, y_lo, z_lo])
        hi = np.array([x + half_cell, y_hi, z_hi])
        sides.append(_on_ground(Side(name, apples, access, lo, hi, row_y, ground, lift)))
    return sides
