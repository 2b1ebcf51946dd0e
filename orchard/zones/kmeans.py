"""Distance-constrained k-means (Oliva et al. 2014), the HOPP paper's zoning.

Start from the Hegselmann-Krause centres and alternate:

* assignment: each apple goes to its nearest centre if that centre is within
  ``beta/2``; apples with no such centre open new zones (the lowest-index
  unassigned apple becomes a centre and takes every unassigned apple within
  ``beta/2`` of it, repeated until none is left);
* update: each centre moves to the mean of its apples; empty zones vanish;

until the assignment repeats or the iteration budget runs out. The last step is
always an assignment, so every apple lies within ``beta/2`` of its zone's
centre. Finally any zone whose minimum enclosing ball is still wider than
``beta/2`` is split with 2-means until every zone passes (a guard: after a
final assignment it does not trigger).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from orchard.zones.ball import min_enclosing_ball

DEFAULT_ITERATIONS = 100
RADIUS_ATOL_M = 1e-9


@dataclass(frozen=True, eq=False)
class KMeansResult:
    """Labels (n,) numbered 0..k-1 (by smallest apple index) and zone centroids (k, 3)."""

    labels: np.ndarray
    centers: np.ndarray
    iterations: int
    converged: bool
    splits: int


def compact_labels(labels: np.ndarray) -> np.ndarray:
    """Renumber labels 0..k-1 by the smallest apple index in each zone."""
    _, first, inv = np.unique(labels, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[inv].astype(np.int64)


def _means(xyz: np.ndarray, labels: np.ndarray) -> np.ndarray:
    k = int(labels.max()) + 1
    cnt = np.bincount(labels, minlength=k).astype(np.float64)
    return (
        np.column_stack([np.bincount(labels, weights=xyz[:, d], minlength=k) for d in range(3)])
        / cnt[:, None]
    )


def _assign(xyz: np.ndarray, centers: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Labels into ``centers`` (extended by new zones) and the extended centres."""
    n = len(xyz)
    labels = np.full(n, -1, dtype=np.int64)
    if len(centers):
        dist, idx = cKDTree(centers).query(xyz)
        ok = dist <= radius
        labels[ok] = idx[ok]
    new_centers = [c for c in centers]
    free = np.flatnonzero(labels < 0)
    if free.size:
        tree = cKDTree(xyz[free])
        open_ = np.ones(free.size, dtype=bool)
        for pos in range(free.size):
            if not open_[pos]:
                continue
            near = np.asarray(tree.query_ball_point(xyz[free[pos]], radius), dtype=np.int64)
            near = near[open_[near]]
            labels[free[near]] = len(new_centers)
            open_[near] = False
            new_centers.append(xyz[free[pos]].copy())
    return labels, np.asarray(new_centers, dtype=np.float64).reshape(-1, 3)


def two_means(pts: np.ndarray, iterations: int = 50) -> np.ndarray:
    """Split ``pts`` into two non-empty groups; deterministic farthest-pair start."""
    a = int(np.argmax(np.linalg.norm(pts - pts.mean(axis=0), axis=1)))
    b = int(np.argmax(np.linalg.norm(pts - pts[a], axis=1)))
    c = np.stack([pts[a], pts[b]])
    lab = np.zeros(len(pts), dtype=np.int64)
    for _ in range(iterations):
        d = np.linalg.norm(pts[:, None, :] - c[None, :, :], axis=2)
        new = np.argmin(d, axis=1)
        if np.all(new == new[0]):  # keep both sides non-empty
            new[b] = 1 - new[0]
        if np.array_equal(new, lab):
            break
        lab = new
        c = np.stack([pts[lab == 0].mean(axis=0), pts[lab == 1].mean(axis=0)])
    return lab


def split_wide_zones(xyz: np.ndarray, labels: np.ndarray, radius: float) -> tuple[np.ndarray, int]:
    """Split (2-means) every zone whose enclosing ball exceeds ``radius`` until none does."""
    labels = labels.copy()
    splits = 0
    todo = list(range(int(labels.max()) + 1))
    nxt = len(todo)
    while todo:
        z = todo.pop()
        members = np.flatnonzero(labels == z)
        if len(members) <= 1:
            continue
        if min_enclosing_ball(xyz[members]).radius_m <= radius + RADIUS_ATOL_M:
            continue
        side = two_means(xyz[members])
        labels[members[side == 1]] = nxt
        todo.extend([z, nxt])
        nxt += 1
        splits += 1
    return compact_labels(labels), splits


def constrained_kmeans(
    xyz: np.ndarray,
    beta_m: float,
    init_centers: np.ndarray,
    max_iterations: int = DEFAULT_ITERATIONS,
) -> KMeansResult:
    """Distance-constrained k-means from ``init_centers`` (k0, 3); zones of radius beta/2."""
    pts = np.asarray(xyz, dtype=np.float64)
    radius = beta_m / 2.0
    centers = np.asarray(init_centers, dtype=np.float64).reshape(-1, 3)
    labels, centers = _assign(pts, centers, radius)
    converged = False
    it = 0
    while it < max_iterations:
        it += 1
        labels = compact_labels(labels)
        centers = _means(pts, labels)
        new_labels, new_centers = _assign(pts, centers, radius)
        same = len(new_centers) == len(centers) and np.array_equal(new_labels, labels)
        labels, centers = new_labels, new_centers
        if same:
            converged = True
            break
    labels_out, splits = split_wide_zones(pts, compact_labels(labels), radius)
    return KMeansResult(
        labels=labels_out,
        centers=_means(pts, labels_out),
        iterations=it,
        converged=converged,
        splits=splits,
    )
