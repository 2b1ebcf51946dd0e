"""Candidate shoulder positions for one tree side.

A candidate lies in the side's workspace: inside its box (the lift range in z, above
the ground under it), on the side's own half of the row line, and within ``beta/2``
of at least one of its apples. Three sources, in this order (the order is the set
cover's tie-break):

1. a lattice of spacing ``spacing_m`` (``GRID_SPACING_M``) over the box, aligned to
   the box's corner;
2. points around hard apples (:func:`around_apples`): shells of Fibonacci directions
   at a few fractions of ``beta/2`` around each apple that the lattice reaches from
   fewer than ``REFINE_BELOW`` free positions (apples deep in the wood, reachable only
   through small gaps);
3. for each spacing of ``REFINE_LEVELS_M`` in turn, the 26 lattice neighbours at that
   spacing (:func:`neighbours`) of the positions the set cover's LP over the candidates
   so far uses: the candidates are refined where the cover is decided (the LP is
   solved in :mod:`orchard.reach.cover`).

Freedom of the shoulder and clear approaches are the oracle's business, not this
module's.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from orchard.reach.sides import Side, in_lift

GRID_SPACING_M = 0.3
REFINE_LEVELS_M: tuple[float, ...] = (0.15, 0.075)
REFINE_BELOW = 6
REFINE_DIRECTIONS = 40
REFINE_FRACTIONS = (0.35, 0.65, 0.92)
MAX_GRID_POINTS = 400_000  # a side box needing more is refused by coarsening the lattice


def workspace(side: Side) -> tuple[np.ndarray, np.ndarray]:
    """The side's box with its y range cut at the row line (shoulders never cross it)."""
    lo, hi = side.lo.astype(np.float64).copy(), side.hi.astype(np.float64).copy()
    if math.isfinite(side.row_y_m):
        if side.name == "south":
            hi[1] = min(hi[1], side.row_y_m)
        elif side.name == "north":
            lo[1] = max(lo[1], side.row_y_m)
    return lo, hi


def in_workspace(xyz: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    p = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    return np.all((p >= lo) & (p <= hi), axis=1)


def in_side(side: Side, xyz: np.ndarray) -> np.ndarray:
    """Mask of points in the side's workspace: its box cut at the row line, at heights
    the lift reaches above the ground under them."""
    return in_workspace(xyz, *workspace(side)) & in_lift(side, xyz)


def lattice(lo: np.ndarray, hi: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points ``lo + spacing/2 + i * spacing`` inside the box (coarsened if too many)."""
    ext = np.maximum(hi - lo, 0.0)
    h = float(spacing_m)
    while np.prod(np.floor(ext / h) + 1) > MAX_GRID_POINTS:
        h *= 1.25
    axes = [
        lo[d] + np.minimum(h / 2.0, ext[d] / 2.0) + h * np.arange(int(ext[d] // h) + 1)
        for d in range(3)
    ]
    axes = [a[a <= hi[d] + 1e-12] for d, a in enumerate(axes)]
    g = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([c.ravel() for c in g])


def fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (deterministic)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = np.pi * (1.0 + 5.0**0.5) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def around_apples(apples: np.ndarray, reach_m: float) -> np.ndarray:
    """Shells of positions around each apple, inside its reach."""
    dirs = fibonacci_sphere(REFINE_DIRECTIONS)
    shells = np.concatenate([f * reach_m * dirs for f in REFINE_FRACTIONS])
    return (np.asarray(apples, dtype=np.float64).reshape(-1, 1, 3) + shells[None]).reshape(-1, 3)


def near_apples(cands: np.ndarray, apples: np.ndarray, reach_m: float) -> np.ndarray:
    """Mask of candidates within ``reach_m`` of at least one apple."""
    if len(cands) == 0 or len(apples) == 0:
        return np.zeros(len(cands), dtype=bool)
    d, _ = cKDTree(apples).query(cands, distance_upper_bound=reach_m * (1 + 1e-12))
    return np.isfinite(d)


def base_candidates(side: Side, apples: np.ndarray, reach_m: float, spacing_m: float) -> np.ndarray:
    """Source 1: the lattice over the workspace, where it is near apples."""
    pts = lattice(*workspace(side), spacing_m)
    return pts[near_apples(pts, apples, reach_m) & in_lift(side, pts)]


def neighbours(points: np.ndarray, spacing_m: float) -> np.ndarray:
    """The 26 lattice neighbours at ``spacing_m`` of each point (the points themselves
    excluded), duplicates removed, in a fixed order."""
    steps = np.array(
        [
            (i, j, k)
            for i in (-1, 0, 1)
            for j in (-1, 0, 1)
            for k in (-1, 0, 1)
            if (i, j, k) != (0, 0, 0)
        ],
        dtype=np.float64,
    )
    pts = (np.asarray(points, dtype=np.float64).reshape(-1, 1, 3) + spacing_m * steps).reshape(
        -1, 3
    )
    pts = np.round(pts, 9) + 0.0  # + 0.0: a rounded -0.0 becomes 0.0, one point
    # sorted by x, then y, then z, and each point once: np.unique(pts, axis=0), 4x faster
    pts = pts[np.lexsort((pts[:, 2], pts[:, 1], pts[:, 0]))]
    first = np.ones(len(pts), dtype=bool)
    first[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    return pts[first]


def refine_candidates(side: Side, hard: np.ndarray, reach_m: float) -> np.ndarray:
    """Source 2: positions around the ``hard`` apples, in the workspace."""
    pts = around_apples(hard, reach_m)
    return pts[in_side(side, pts)]
