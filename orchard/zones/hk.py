"""Hegselmann-Krause opinion dynamics: the number of zones and their first centres.

Every opinion (initially an apple position) moves, synchronously, to the mean
of all opinions within the confidence radius of it (itself included). Opinions
that have met stay together forever (they see the same neighbours), so those
closer than a tiny tolerance are merged into one weighted opinion as the run
goes: an exact speed-up up to round-off. Apples at exactly the same point
start as one weighted opinion, so that many duplicates cost no pair search
(100,000 apples at one point are one opinion). The surviving distinct
opinions give ``k`` and the initial centres of the distance-constrained k-means.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

DEFAULT_ITERATIONS = 500


@dataclass(frozen=True, eq=False)
class HKResult:
    """Outcome of a Hegselmann-Krause run.

    ``centers`` (k, 3) are the surviving opinions, ordered by the smallest apple
    index that ends in each; ``labels`` (n,) give each apple's opinion.
    """

    centers: np.ndarray
    labels: np.ndarray
    iterations: int
    converged: bool

    @property
    def k(self) -> int:
        return len(self.centers)


def _merge(
    x: np.ndarray, w: np.ndarray, owner: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Merge opinions within ``tol`` (transitively); weights add, positions average."""
    pairs = cKDTree(x).query_pairs(tol, output_type="ndarray")
    if len(pairs) == 0:
        return x, w, owner
    m = len(x)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    _, comp = connected_components(graph, directed=False)
    # renumber components by first appearance so the order is stable
    _, first, comp = np.unique(comp, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    comp = rank[comp]
    wn = np.bincount(comp, weights=w)
    xn = np.column_stack([np.bincount(comp, weights=w * x[:, d]) for d in range(3)]) / wn[:, None]
    return xn, wn, comp[owner]


def _distinct(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Opinions of the distinct apple positions (in order of first appearance), their
    weights (how many apples share each) and each apple's opinion."""
    _, first, inverse, counts = np.unique(
        pts, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    if len(first) == len(pts):
        return pts.copy(), np.ones(len(pts)), np.arange(len(pts))
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return pts[first[order]].copy(), counts[order].astype(np.float64), rank[inverse.reshape(-1)]


def _step(x: np.ndarray, w: np.ndarray, radius: float) -> np.ndarray:
    pairs = cKDTree(x).query_pairs(radius, output_type="ndarray")
    m = len(x)
    tot_w = w.copy()
    tot = x * w[:, None]
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        tot_w += np.bincount(i, weights=w[j], minlength=m) + np.bincount(
            j, weights=w[i], minlength=m
        )
        for d in range(3):
            tot[:, d] += np.bincount(i, weights=w[j] * x[j, d], minlength=m)
            tot[:, d] += np.bincount(j, weights=w[i] * x[i, d], minlength=m)
    return tot / tot_w[:, None]


def hegselmann_krause(
    xyz: np.ndarray,
    radius_m: float,
    max_iterations: int = DEFAULT_ITERATIONS,
    merge_tol_m: float | None = None,
) -> HKResult:
    """Run HK dynamics on ``xyz`` (n, 3) with confidence radius ``radius_m``.

    Stops when no opinion moves more than ``1e-9 * radius_m`` in a step, or
    after ``max_iterations`` steps. Final opinions closer than ``merge_tol_m``
    (default ``1e-3 * radius_m``) count as one.
    """
    pts = np.asarray(xyz, dtype=np.float64)
    tiny = 1e-9 * radius_m
    final_tol = 1e-3 * radius_m if merge_tol_m is None else merge_tol_m
    x, w, owner = _merge(*_distinct(pts), tiny)
    converged = False
    it = 0
    while it < max_iterations:
        it += 1
        xn = _step(x, w, radius_m)
        moved = float(np.max(np.linalg.norm(xn - x, axis=1)))
        x, w, owner = _merge(xn, w, owner, tiny)
        if moved <= tiny:
            converged = True
            break
    x, w, owner = _merge(x, w, owner, final_tol)
    # order opinions by the smallest apple index holding them
    first = np.full(len(x), len(pts), dtype=np.int64)
    np.minimum.at(first, owner, np.arange(len(pts)))
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    centers = np.ascontiguousarray(x[order])
    labels = rank[owner].astype(np.int64)
    return HKResult(centers=centers, labels=labels, iterations=it, converged=converged)
