"""The space a shoulder may move in: clear of wood *and* at a height the lift reaches.

The move planners ask a :class:`~orchard.collision.interfaces.Checker` whether a point
or a sweep is clear of wood. On a slope a side's box spans the lift range over its
lowest and highest ground, so a detour sampled in the box may leave the lift range
where the ground is lower or higher (:mod:`orchard.reach.sides`). :class:`LiftChecker`
answers for the planners with the lift's range added: a point is valid when it is in
the lift range above the ground under it and clear of wood; a sweep, when both ends
are in the lift range and it is clear of wood (every waypoint of a move the planners
keep is then reachable by the lift, as the validator checks). On flat ground the box's
z range is the lift range and the box alone keeps moves in it.
"""

from __future__ import annotations

import math

import numpy as np

from orchard.collision.interfaces import Checker
from orchard.reach.sides import Side, in_lift

CELL_M = 0.25  # the ground's heights are kept at the centres of cells this wide
PAD_M = 0.5  # the cells reach this far beyond the side's box (the planning box is larger)


class _LiftGrid:
    """The ground's height at the centres of ``CELL_M`` cells over a side's box, and the
    band of heights above it that are in the lift range wherever the ground lies
    within a cell."""

    def __init__(self, side: Side) -> None:
        self.x0, self.y0 = float(side.lo[0]) - PAD_M, float(side.lo[1]) - PAD_M
        nx = max(1, math.ceil((float(side.hi[0]) + PAD_M - self.x0) / CELL_M))
        ny = max(1, math.ceil((float(side.hi[1]) + PAD_M - self.y0) / CELL_M))
        cx = self.x0 + (np.arange(nx) + 0.5) * CELL_M
        cy = self.y0 + (np.arange(ny) + 0.5) * CELL_M
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        centres = np.column_stack([gx.ravel(), gy.ravel()])
        self.ground_m = side.ground.heights_m(centres).reshape(nx, ny).tolist()
        self.n = (nx, ny)
        slack = side.ground.max_slope() * CELL_M * math.sqrt(0.5) + 1e-9
        self.band_m = (side.lift_m[0] + slack, side.lift_m[1] - slack)

    def sure(self, x: float, y: float, z: float) -> bool:
        """``(x, y, z)`` is in the lift range whatever the ground within its cell."""
        i = math.floor((x - self.x0) / CELL_M)
        j = math.floor((y - self.y0) / CELL_M)
        if not (0 <= i < self.n[0] and 0 <= j < self.n[1]):
            return False
        h = z - self.ground_m[i][j]
        return self.band_m[0] <= h <= self.band_m[1]


class LiftChecker:
    """``checker``'s answers restricted to points the lift of ``side`` reaches.

    The ground's height is kept at the centre of each cell of a grid over the side's
    box; under any point of a cell it differs from that by at most the ground's
    steepest slope times half the cell's diagonal (:meth:`Ground.max_slope`). A
    height that is in the lift range however the ground lies within that is accepted
    at once; the others (within about a centimetre of the lift's ends on a gentle
    slope, or off the grid) are measured above the ground under them. :meth:`over`
    gives the same lift range over another checker (the grid made once)."""

    def __init__(self, checker: Checker, side: Side, _grid: _LiftGrid | None = None) -> None:
        self.checker = checker
        self.side = side
        self._grid = _LiftGrid(side) if _grid is None else _grid

    def over(self, checker: Checker) -> LiftChecker:
        """This lift range over ``checker``."""
        return LiftChecker(checker, self.side, self._grid)

    def _lifted(self, *points: tuple[float, float, float]) -> bool:
        if all(self._grid.sure(*p) for p in points):
            return True
        return bool(in_lift(self.side, np.array(points, dtype=np.float64)).all())

    def point_free(self, xyz: np.ndarray) -> bool:
        x, y, z = np.asarray(xyz, dtype=np.float64).reshape(3).tolist()
        return self.point_free_xyz(x, y, z)

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        ax, ay, az = np.asarray(a, dtype=np.float64).reshape(3).tolist()
        bx, by, bz = np.asarray(b, dtype=np.float64).reshape(3).tolist()
        return self.segment_free_xyz(ax, ay, az, bx, by, bz)

    # The OMPL callbacks ask with plain floats (orchard.collision.detour); the wood is
    # then asked the same way when its checker can be.
    def point_free_xyz(self, x: float, y: float, z: float) -> bool:
        """:meth:`point_free` of the point ``(x, y, z)``."""
        if not self._lifted((x, y, z)):
            return False
        inner = getattr(self.checker, "point_free_xyz", None)
        if inner is not None:
            return bool(inner(x, y, z))
        return self.checker.point_free(np.array([x, y, z]))

    def segment_free_xyz(
        self, ax: float, ay: float, az: float, bx: float, by: float, bz: float
    ) -> bool:
        """:meth:`segment_free` of the segment ``(ax, ay, az) -> (bx, by, bz)``."""
        if not self._lifted((ax, ay, az), (bx, by, bz)):
            return False
        inner = getattr(self.checker, "segment_free_xyz", None)
        if inner is not None:
            return bool(inner(ax, ay, az, bx, by, bz))
        return self.checker.segment_free(np.array([ax, ay, az]), np.array([bx, by, bz]))
