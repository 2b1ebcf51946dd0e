"""Exact capsule geometry in pure numpy: the reference checker.

A capsule is a segment ``p0 -> p1`` with a radius: every point within
``radius`` of the segment. A sphere of radius ``r`` swept along ``a -> b``
touches a capsule exactly when the distance between the two segments is at
most ``r + radius``, so every question here reduces to segment distances.
"""

from __future__ import annotations

import numpy as np

from orchard.errors import InputError

_PARALLEL_EPS = 1e-12


def as_capsules(
    p0: np.ndarray, p1: np.ndarray, radius_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate and return capsule arrays as float64 ``(b, 3), (b, 3), (b,)``."""
    a = np.asarray(p0, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(p1, dtype=np.float64).reshape(-1, 3)
    r = np.asarray(radius_m, dtype=np.float64).reshape(-1)
    if r.size == 1 and len(a) != 1:
        r = np.full(len(a), float(r[0]))
    if not (len(a) == len(b) == len(r)):
        raise InputError(
            f"capsule arrays differ in length: p0 {len(a)}, p1 {len(b)}, radius {len(r)}"
        )
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(np.isfinite(r))):
        raise InputError("capsule coordinates and radii must be finite")
    if np.any(r < 0):
        raise InputError(f"capsule radius_m must be >= 0, got {float(r.min())}")
    return a, b, r


def capsule_boxes(p0: np.ndarray, p1: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding boxes ``(lo, hi)`` of capsules, radius included."""
    lo = np.minimum(p0, p1) - r[:, None]
    hi = np.maximum(p0, p1) + r[:, None]
    return np.ascontiguousarray(lo), np.ascontiguousarray(hi)


def point_segment_distance(x: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Distance from points ``x`` to segments ``p0 -> p1`` (arrays broadcast on ``(..., 3)``)."""
    x = np.asarray(x, dtype=np.float64)
    d = p1 - p0
    dd = np.einsum("...i,...i->...", d, d)
    w = x - p0
    safe = np.where(dd > 0.0, dd, 1.0)
    t = np.clip(np.einsum("...i,...i->...", w, d) / safe, 0.0, 1.0)
    t = np.where(dd > 0.0, t, 0.0)
    diff = w - t[..., None] * d
    return np.sqrt(np.einsum("...i,...i->...", diff, diff))


def segment_segment_distance(
    a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray
) -> np.ndarray:
    """Distance between segments ``a0 -> a1`` and ``b0 -> b1`` (broadcast on ``(..., 3)``).

    Closest points by clamped parameters (Ericson, Real-Time Collision Detection
    5.1.9), vectorised; degenerate (zero-length) segments are points.
    """
    a0 = np.asarray(a0, dtype=np.float64)
    b0 = np.asarray(b0, dtype=np.float64)
    d1 = np.asarray(a1, dtype=np.float64) - a0
    d2 = np.asarray(b1, dtype=np.float64) - b0
    r = a0 - b0
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    a, e, f, c, b = np.broadcast_arrays(a, e, f, c, b)
    a_ok = a > 0.0
    e_ok = e > 0.0
    a_s = np.where(a_ok, a, 1.0)
    e_s = np.where(e_ok, e, 1.0)
    denom = a * e - b * b
    general = denom > _PARALLEL_EPS * a * e
    s = np.where(general, np.clip((b * f - c * e) / np.where(general, denom, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e_s
    # t out of range: clamp it and recompute s for the clamped t
    s = np.where(t < 0.0, np.clip(-c / a_s, 0.0, 1.0), s)
    s = np.where(t > 1.0, np.clip((b - c) / a_s, 0.0, 1.0), s)
    t = np.clip(t, 0.0, 1.0)
    # degenerate cases
    s = np.where(a_ok, s, 0.0)
    t = np.where(a_ok, t, np.clip(f / e_s, 0.0, 1.0))
    s = np.where(a_ok & ~e_ok, np.clip(-c / a_s, 0.0, 1.0), s)
    t = np.where(e_ok, t, 0.0)
    diff = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(np.einsum("...i,...i->...", diff, diff))


class CapsuleChecker:
    """Exact numpy :class:`~orchard.collision.interfaces.Checker` against solid capsules.

    ``point_free(x)``: the sphere of ``sphere_radius_m`` at ``x`` is farther than
    touching from every capsule; ``segment_free(a, b)``: the same for the sphere
    swept along ``a -> b``. Touching counts as a hit.
    """

    def __init__(
        self,
        capsule_p0: np.ndarray,
        capsule_p1: np.ndarray,
        capsule_radius_m: np.ndarray,
        sphere_radius_m: float,
    ) -> None:
        if not (np.isfinite(sphere_radius_m) and sphere_radius_m >= 0.0):
            raise InputError(f"sphere_radius_m must be >= 0, got {sphere_radius_m}")
        self.p0, self.p1, self.radius_m = as_capsules(capsule_p0, capsule_p1, capsule_radius_m)
        self.sphere_radius_m = float(sphere_radius_m)
        self.n_point_checks = 0
        self.n_segment_checks = 0

    def clearance(self, a: np.ndarray, b: np.ndarray | None = None) -> float:
        """Smallest gap between wood and the segment ``a -> b`` (or point ``a``), radius 0."""
        a = np.asarray(a, dtype=np.float64).reshape(3)
        if len(self.p0) == 0:
            return float("inf")
        if b is None:
            dist = point_segment_distance(a, self.p0, self.p1)
        else:
            b = np.asarray(b, dtype=np.float64).reshape(3)
            dist = segment_segment_distance(a, b, self.p0, self.p1)
        return float(np.min(dist - self.radius_m))

    def point_free(self, xyz: np.ndarray) -> bool:
        self.n_point_checks += 1
        return self.clearance(xyz) > self.sphere_radius_m

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        self.n_segment_checks += 1
        return self.clearance(a, b) > self.sphere_radius_m

    def segment_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        self.n_segment_checks += 1
        return self.clearance(a, b) > float(radius_m)

    def segments_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> np.ndarray:
        """``(n,)`` bools: :meth:`segment_free_radius` of each ``a[i] -> b[i]`` (one by one,
        so a subclass's answer for one sweep is its answer here)."""
        a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        return np.array(
            [self.segment_free_radius(a[i], b[i], radius_m) for i in range(len(a))], dtype=bool
        )

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Vectorised ``segment_free`` for many segments ``a[i] -> b[i]`` (``(n, 3)`` each)."""
        a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        self.n_segment_checks += len(a)
        if len(self.p0) == 0:
            return np.ones(len(a), dtype=bool)
        dist = segment_segment_distance(a[:, None], b[:, None], self.p0[None], self.p1[None])
        return np.all(dist - self.radius_m[None] > self.sphere_radius_m, axis=1)
