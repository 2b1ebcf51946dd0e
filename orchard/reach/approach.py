"""The arm's straight approach: from the shoulder towards an apple, stopping short of it.

The arm is a sphere of ``arm_radius_m`` swept from the shoulder towards the apple
centre. It may touch wood only within the last ``stop_m + apple radius`` before the
centre (apples hang from branches; ``stop_m`` is the stem allowance plus the arm's
radius, :func:`stop_short_m`). An apple closer than that needs only the sphere at the
shoulder free. The end points of the checked sweeps are
:func:`orchard.collision.reach.approach_ends`, the rule
:func:`orchard.collision.reachable_from` checks; this module holds the two distances.
"""

from __future__ import annotations


def stop_short_m(stem_allowance_m: float, arm_radius_m: float) -> float:
    """How far before an apple's surface the checked sweep of the arm ends.

    ``stem_allowance_m`` is measured from the apple's surface to the arm's rounded tip,
    so the sweep of a sphere of the arm's radius stops that radius earlier."""
    return float(stem_allowance_m) + float(arm_radius_m)


def arm_sweep(
    arm_radius_m: float, arm_clearance_m: float, stem_allowance_m: float
) -> tuple[float, float]:
    """``(radius_m, stop_m)`` of the sweep every planned approach is checked with: the
    arm's radius plus its clearance, stopping that much plus the stem allowance short
    of the apple's surface (so the clearance holds all the way to the allowance)."""
    radius = float(arm_radius_m) + float(arm_clearance_m)
    return radius, stop_short_m(stem_allowance_m, radius)
