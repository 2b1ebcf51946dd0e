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

import numpy as np

from orchard.collision.interfaces import Checker
from orchard.reach.sides import Side, in_lift

SPAN_STEP_M = 0.25


class LiftChecker:
    """``checker``'s answers restricted to points the lift of ``side`` reaches.

    Heights inside the band the lift reaches over the whole box (above its highest
    ground plus the lift's bottom, below its lowest ground plus the lift's top, the
    ground's span widened by what its steepest slope allows between the span's samples)
    are accepted without looking up the ground; the rest are measured above the ground
    under them."""

    def __init__(self, checker: Checker, side: Side) -> None:
        self.checker = checker
        self.side = side
        # the span is sampled every SPAN_STEP_M: between samples the ground may rise or
        # fall by up to half a step at its steepest slope
        g_lo, g_hi = side.ground.span_m(side.lo, side.hi, step_m=SPAN_STEP_M)
        slack = side.ground.max_slope() * SPAN_STEP_M / 2.0 + 1e-9
        self._sure_m = (g_hi + slack + side.lift_m[0], g_lo - slack + side.lift_m[1])

    def _lifted(self, *points: np.ndarray) -> bool:
        lo, hi = self._sure_m
        if all(lo <= p[2] <= hi for p in points):
            return True
        return bool(in_lift(self.side, np.vstack(points)).all())

    def point_free(self, xyz: np.ndarray) -> bool:
        p = np.asarray(xyz, dtype=np.float64).reshape(3)
        return self._lifted(p) and self.checker.point_free(p)

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        a = np.asarray(a, dtype=np.float64).reshape(3)
        b = np.asarray(b, dtype=np.float64).reshape(3)
        return self._lifted(a, b) and self.checker.segment_free(a, b)
