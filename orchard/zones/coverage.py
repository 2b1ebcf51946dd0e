"""Candidate ball centres and the apple sets their balls cover (shared by cover and bounds)."""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from orchard.errors import InputError

MAX_DENSE_GRID = 1_000_000  # a larger grid keeps only the points near apples
NEAR_CELLS = 4  # ... within this many spacings of an apple, per axis
MAX_GRID = 4_000_000  # more candidate points than this: refused


def _ticks(lo: float, hi: float, offset: float, spacing_m: float) -> np.ndarray:
    start = lo + offset - spacing_m * np.floor(offset / spacing_m)
    if start > lo:
        start -= spacing_m
    count = int(np.floor((hi + spacing_m - start) / spacing_m)) + 1
    if count > MAX_GRID:
        raise InputError(
            f"apples span {hi - lo:g} m, too wide for one tree's zone grid "
            f"({count} points at {spacing_m:g} m spacing)"
        )
    ticks = np.arange(start, hi + spacing_m, spacing_m)
    return np.clip(ticks, lo, hi)


def grid_centers(xyz: np.ndarray, spacing_m: float, offset: np.ndarray | None = None) -> np.ndarray:
    """Grid points (m, 3) with the given spacing over the apples' bounding box.

    ``offset`` (3,) in ``[0, spacing)`` shifts the lattice; centres outside the
    box are never needed (projecting a centre onto the box only brings it
    closer to every apple). A grid of more than :data:`MAX_DENSE_GRID` points
    (apples spread far apart) keeps only the points within :data:`NEAR_CELLS`
    spacings of an apple along every axis, which holds every grid point within
    ``(NEAR_CELLS - 1) * spacing_m`` of an apple; more than :data:`MAX_GRID`
    points is an :class:`~orchard.errors.InputError`. Points come sorted.
    """
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    off = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
    axes = [_ticks(float(lo[d]), float(hi[d]), float(off[d]), spacing_m) for d in range(3)]
    if np.prod([float(len(a)) for a in axes]) > MAX_DENSE_GRID:
        return _near_apples(xyz, axes)
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return np.unique(g, axis=0)


def _near_apples(xyz: np.ndarray, axes: list[np.ndarray]) -> np.ndarray:
    """The lattice points within NEAR_CELLS ticks of an apple's cell on every axis."""
    cells = np.column_stack(
        [
            np.clip(np.searchsorted(a, xyz[:, d], side="right") - 1, 0, len(a) - 1)
            for d, a in enumerate(axes)
        ]
    )
    cells = np.unique(cells, axis=0)
    steps = np.arange(-NEAR_CELLS, NEAR_CELLS + 1)
    for d, a in enumerate(axes):
        grown = np.repeat(cells, len(steps), axis=0)
        grown[:, d] = np.clip(grown[:, d] + np.tile(steps, len(cells)), 0, len(a) - 1)
        cells = np.unique(grown, axis=0)
        if len(cells) > MAX_GRID:
            raise InputError(
                f"{len(xyz)} apples spread too wide for one tree's zone grid "
                f"(more than {MAX_GRID} candidate points)"
            )
    points = np.column_stack([a[cells[:, d]] for d, a in enumerate(axes)])
    return np.unique(points, axis=0)


def close_pair_midpoints(
    xyz: np.ndarray, max_dist_m: float, tree: cKDTree, neighbours: int = 8
) -> np.ndarray:
    """Midpoints (m, 3) of each apple with its nearest ``neighbours`` within ``max_dist_m``."""
    if len(xyz) < 2:
        return np.zeros((0, 3))
    kk = min(neighbours + 1, len(xyz))
    dist, idx = tree.query(xyz, k=kk, distance_upper_bound=max_dist_m)
    i = np.repeat(np.arange(len(xyz)), kk - 1)
    j = idx[:, 1:].ravel()
    ok = np.isfinite(dist[:, 1:].ravel()) & (j < len(xyz))
    i, j = i[ok], j[ok]
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    pairs = np.unique(np.column_stack([lo, hi]), axis=0)
    if len(pairs) == 0:
        return np.zeros((0, 3))
    return 0.5 * (xyz[pairs[:, 0]] + xyz[pairs[:, 1]])


def coverage_matrix(
    tree: cKDTree, n: int, centers: np.ndarray, radius_m: float
) -> tuple[csr_matrix, np.ndarray]:
    """Sparse 0/1 matrix (m', n) of the distinct non-empty apple sets covered by the balls.

    Row r is the set of apples within ``radius_m`` of centre ``keep[r]``; of
    several centres with the same set only the first is kept. Returns
    ``(matrix, keep)``.
    """
    sets = tree.query_ball_point(centers, radius_m)
    seen: dict[bytes, int] = {}
    keep: list[int] = []
    rows: list[np.ndarray] = []
    for c, members in enumerate(sets):
        if not members:
            continue
        arr = np.sort(np.asarray(members, dtype=np.int64))
        key = arr.tobytes()
        if key in seen:
            continue
        seen[key] = c
        keep.append(c)
        rows.append(arr)
    indptr = np.zeros(len(rows) + 1, dtype=np.int64)
    indptr[1:] = np.cumsum([len(r) for r in rows])
    indices = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    data = np.ones(len(indices), dtype=np.float64)
    mat = csr_matrix((data, indices, indptr), shape=(len(rows), n))
    return mat, np.asarray(keep, dtype=np.int64)


def drop_dominated(mat: csr_matrix, keep: np.ndarray) -> tuple[csr_matrix, np.ndarray]:
    """Remove sets strictly contained in another set (never needed by a minimum cover)."""
    m = mat.shape[0]
    if m <= 1:
        return mat, keep
    sizes = np.asarray(mat.sum(axis=1)).ravel()
    inter = (mat @ mat.T).tocoo()
    # row i is dominated by j when |S_i & S_j| == |S_i| and (|S_j| > |S_i| or j < i)
    i, j, v = inter.row, inter.col, inter.data
    sub = (i != j) & (v == sizes[i]) & ((sizes[j] > sizes[i]) | (j < i))
    dominated = np.zeros(m, dtype=bool)
    dominated[i[sub]] = True
    alive = np.flatnonzero(~dominated)
    return mat[alive], keep[alive]
