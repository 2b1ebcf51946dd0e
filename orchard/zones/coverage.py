"""Candidate ball centres and the apple sets their balls cover (shared by cover and bounds)."""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree


def grid_centers(xyz: np.ndarray, spacing_m: float, offset: np.ndarray | None = None) -> np.ndarray:
    """Grid points (m, 3) with the given spacing over the apples' bounding box.

    ``offset`` (3,) in ``[0, spacing)`` shifts the lattice; centres outside the
    box are never needed (projecting a centre onto the box only brings it
    closer to every apple).
    """
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    off = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
    axes = []
    for d in range(3):
        start = lo[d] + off[d] - spacing_m * np.floor(off[d] / spacing_m)
        if start > lo[d]:
            start -= spacing_m
        ticks = np.arange(start, hi[d] + spacing_m, spacing_m)
        axes.append(np.clip(ticks, lo[d], hi[d]))
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return np.unique(g, axis=0)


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
