"""Can the arm reach an apple from the shoulder along a straight line?"""

from __future__ import annotations

import numpy as np

from orchard.collision.interfaces import RadiusChecker
from orchard.errors import InputError


def approach_ends(
    shoulders: np.ndarray, apples: np.ndarray, apple_radius_m: np.ndarray, stop_m: float
) -> np.ndarray:
    """``(p, 3)`` end points of the checked arm sweeps ``shoulders[i] -> end[i]``: the
    sweep stops ``stop_m`` plus the apple's radius short of its centre, or stays at
    the shoulder when the apple is closer than that (see :func:`reachable_from`)."""
    s = np.asarray(shoulders, dtype=np.float64).reshape(-1, 3)
    d = np.asarray(apples, dtype=np.float64).reshape(-1, 3) - s
    dist = np.sqrt(np.einsum("ij,ij->i", d, d))
    keep = dist - float(stop_m) - np.asarray(apple_radius_m, dtype=np.float64).reshape(-1)
    frac = np.where(keep > 0.0, keep / np.where(dist > 0.0, dist, 1.0), 0.0)
    return s + d * frac[:, None]


def reachable_from(
    shoulder_xyz: np.ndarray,
    apple_xyz: np.ndarray,
    apple_radius_m: np.ndarray | float,
    scene: RadiusChecker,
    *,
    arm_radius_m: float,
    stem_allowance_m: float = 0.05,
) -> np.ndarray:
    """``(n,)`` bools: the arm's straight approach to each apple is clear of wood.

    The arm is a sphere of ``arm_radius_m`` swept from the shoulder towards the
    apple centre; it must touch no wood except within the last
    ``stem_allowance_m + apple_radius_m`` before the centre (apples hang from
    branches). The checked sweep ends that far short of the centre, so its end
    cap (``arm_radius_m`` deep) still reaches a little into the allowance. An
    apple closer than the allowance needs only the sphere at the shoulder free.
    Distance to the apple (the reach) is not checked here.
    """
    s = np.asarray(shoulder_xyz, dtype=np.float64).reshape(3)
    apples = np.asarray(apple_xyz, dtype=np.float64).reshape(-1, 3)
    radius = np.broadcast_to(np.asarray(apple_radius_m, dtype=np.float64), (len(apples),))
    if not (np.isfinite(arm_radius_m) and arm_radius_m >= 0.0):
        raise InputError(f"arm_radius_m must be >= 0, got {arm_radius_m}")
    if not (np.isfinite(stem_allowance_m) and stem_allowance_m >= 0.0):
        raise InputError(f"stem_allowance_m must be >= 0, got {stem_allowance_m}")
    if np.any(radius < 0.0):
        raise InputError(f"apple_radius_m must be >= 0, got {float(radius.min())}")
    starts = np.broadcast_to(s, apples.shape)
    ends = approach_ends(starts, apples, radius, stem_allowance_m)
    return np.asarray(scene.segments_free_radius(starts, ends, arm_radius_m), dtype=bool)
