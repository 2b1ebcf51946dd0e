"""The arm's straight approach: from the shoulder towards an apple, stopping short of it.

The arm is a sphere of ``arm_radius_m`` swept from the shoulder towards the apple
centre. It may touch wood only within the last ``stop_m + apple radius`` before the
centre (apples hang from branches; ``stop_m`` is the stem allowance plus the arm's
radius, :func:`stop_short_m`). An apple closer than that needs only the sphere at the
shoulder free. This is the same rule as :func:`orchard.collision.reachable_from`, for
many shoulder-apple pairs at once.
"""

from __future__ import annotations

import numpy as np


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


def approach_ends(
    shoulders: np.ndarray, apples: np.ndarray, apple_radius_m: np.ndarray, stop_m: float
) -> np.ndarray:
    """``(p, 3)`` end points of the checked sweeps ``shoulders[i] -> end[i]``."""
    s = np.asarray(shoulders, dtype=np.float64).reshape(-1, 3)
    d = np.asarray(apples, dtype=np.float64).reshape(-1, 3) - s
    dist = np.sqrt(np.einsum("ij,ij->i", d, d))
    keep = dist - float(stop_m) - np.asarray(apple_radius_m, dtype=np.float64).reshape(-1)
    frac = np.where(keep > 0.0, keep / np.where(dist > 0.0, dist, 1.0), 0.0)
    return s + d * frac[:, None]
