"""Distances between points and capsules, and greedy non-overlapping selection.

Capsules are ``(p0[i], p1[i], radius[i])``: the points within ``radius`` of the
segment ``p0[i]-p1[i]``. Balls are ``(centre[j], radius[j])``. All checks are
vectorised; a k-d tree keeps them near-linear in the number of objects.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise distance from ``points[i]`` to the segment ``a[i]-b[i]`` (all shaped (n, 3))."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.einsum("ij,ij->i", points - a, d) / np.where(dd > 0.0, dd, 1.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * d), axis=1)


def wood_gap(
    centres: np.ndarray,
    radii: np.ndarray,
    p0: np.ndarray,
    p1: np.ndarray,
    capsule_radius: np.ndarray,
    reach_m: float = 0.0,
) -> np.ndarray:
    """Smallest surface gap from each ball to any capsule; ``inf`` when none is near.

    The gap of ball ``j`` and capsule ``i`` is ``dist(centre_j, segment_i) -
    radius_j - capsule_radius_i`` (negative: they intersect). Only pairs whose
    gap may be below ``reach_m`` are measured, so every returned value below
    ``reach_m`` is exact and the others are ``inf``.
    """
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    gap = np.full(len(centres), np.inf)
    if len(centres) == 0 or len(p0) == 0:
        return gap
    mid = (p0 + p1) / 2.0
    half = np.linalg.norm(p1 - p0, axis=1) / 2.0
    search = half + capsule_radius + float(np.max(radii)) + reach_m
    hits = cKDTree(centres).query_ball_point(mid, search, return_sorted=False)
    counts = np.fromiter((len(h) for h in hits), dtype=np.int64, count=len(hits))
    if counts.sum() == 0:
        return gap
    cap = np.repeat(np.arange(len(p0)), counts)
    ball = np.fromiter((j for h in hits for j in h), dtype=np.int64, count=int(counts.sum()))
    dist = segment_distance(centres[ball], p0[cap], p1[cap])
    np.minimum.at(gap, ball, dist - radii[ball] - capsule_radius[cap])
    return gap


def greedy_non_overlapping(
    centres: np.ndarray, radii: np.ndarray, n_max: int, margin_m: float = 0.0
) -> np.ndarray:
    """Indices of balls accepted in array order, skipping any that overlaps an accepted one.

    Two balls overlap when their centre distance is below ``r_i + r_j +
    margin_m``. Stops after ``n_max`` acceptances; callers shuffle the input
    to get a random selection and put already-placed balls first.
    """
    n = len(centres)
    if n == 0 or n_max <= 0:
        return np.zeros(0, dtype=np.int64)
    pairs = cKDTree(centres).query_pairs(
        2.0 * float(np.max(radii)) + margin_m, output_type="ndarray"
    )
    if len(pairs):
        d = np.linalg.norm(centres[pairs[:, 0]] - centres[pairs[:, 1]], axis=1)
        pairs = pairs[d < radii[pairs[:, 0]] + radii[pairs[:, 1]] + margin_m]
    both = np.concatenate([pairs, pairs[:, ::-1]]) if len(pairs) else np.zeros((0, 2), np.int64)
    order = np.argsort(both[:, 0], kind="stable")
    nbr = both[order, 1]
    start = np.searchsorted(both[order, 0], np.arange(n + 1))
    blocked = np.zeros(n, dtype=bool)
    accepted: list[int] = []
    for i in range(n):
        if blocked[i]:
            continue
        accepted.append(i)
        if len(accepted) >= n_max:
            break
        blocked[nbr[start[i] : start[i + 1]]] = True
    return np.asarray(accepted, dtype=np.int64)
