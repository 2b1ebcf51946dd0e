"""The validator's own inside test: crossings of the upward vertical ray from a point.

A mesh BVH only sees surfaces, so a waypoint wholly inside a trunk touches nothing.
The ray ``x, y = const, z -> +inf`` (shifted by a fixed sub-nanometre offset so it
does not run through shared edges) crosses the mesh's faces above the point; each
crossed face counts once (``count``) and with the sign of its normal's z (``signed``).
For a watertight mesh with consistent winding, the point is inside when the signed
sum, turned by the mesh's orientation (the sign of its volume), is positive (this
holds for overlapping closed shells too); otherwise when the count is odd.

Both sums add over disjoint parts of a mesh, face by face, so the wood can be tested
piece by piece (:class:`Crossings` per piece) and give exactly the whole mesh's
answer: a piece whose box does not lie above the point adds nothing, and the mesh is
watertight and consistent exactly when every piece is (pieces share no vertex).
"""

from __future__ import annotations

import numba
import numpy as np

RAY_SHIFT_XY = np.array([3.14159e-10, 2.71828e-10])
GRID_FACES = 20000  # meshes with more faces bin them on an xy grid; fewer are scanned


def closed_and_consistent(faces: np.ndarray) -> bool:
    """Every edge in exactly two faces, once each way (an empty mesh is not closed)."""
    f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(f) == 0:
        return False
    if f.min() < 0:
        raise ValueError(f"negative vertex index {int(f.min())} in the faces")
    return bool(_closed(f, int(f.max()) + 1))


@numba.njit(cache=True, nogil=True)
def _closed(f: np.ndarray, n: int) -> bool:
    """:func:`closed_and_consistent` by the edges leaving each vertex (a counting sort,
    no comparison sort): no edge from a vertex to itself, no directed edge twice, and
    every directed edge's reverse present. Then each undirected edge is in exactly two
    faces, once each way."""
    m = f.shape[0] * 3
    start = np.zeros(n + 1, dtype=np.int64)
    for t in range(f.shape[0]):
        for k in range(3):
            a, b = f[t, k], f[t, (k + 1) % 3]
            if a == b:
                return False
            start[a + 1] += 1
    for v in range(n):
        start[v + 1] += start[v]
    head = np.empty(m, dtype=np.int64)
    fill = start[:-1].copy()
    for t in range(f.shape[0]):
        for k in range(3):
            a = f[t, k]
            head[fill[a]] = f[t, (k + 1) % 3]
            fill[a] += 1
    for a in range(n):
        for i in range(start[a], start[a + 1]):
            b = head[i]
            for j in range(i + 1, start[a + 1]):
                if head[j] == b:  # the directed edge a -> b twice
                    return False
            back = False
            for j in range(start[b], start[b + 1]):
                if head[j] == a:
                    back = True
                    break
            if not back:
                return False
    return True


def volume6(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Six times the signed volume the faces enclose (positive: outward normals): the
    sum of ``a . (b x c)`` over the faces (the terms compiled, summed by numpy)."""
    if len(faces) == 0:
        return 0.0
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    return float(_volume_terms(v, f).sum())


@numba.njit(cache=True, nogil=True)
def _volume_terms(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    out = np.empty(f.shape[0])
    for t in range(f.shape[0]):
        a, b, c = v[f[t, 0]], v[f[t, 1]], v[f[t, 2]]
        cross_x = b[1] * c[2] - b[2] * c[1]
        cross_y = b[2] * c[0] - b[0] * c[2]
        cross_z = b[0] * c[1] - b[1] * c[0]
        out[t] = a[0] * cross_x + a[1] * cross_y + a[2] * cross_z
    return out


class Crossings:
    """Ray crossings of one mesh (a piece of the wood). A face can be crossed only when
    its xy box holds the ray and it reaches above the point; those faces are found by
    an xy grid (large meshes) or a scan (small ones), then tested exactly, so the answer
    does not depend on the grid."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
        self._a, self._b, self._c, self._sign, self._box = _faces_seen(v, f)
        self._grid = len(self._sign) > GRID_FACES
        if not self._grid:
            return
        lo, hi = self._box[0:2].T, self._box[2:4].T  # the faces' xy boxes
        ext = hi - lo
        span = float(np.max(lo.max(axis=0) - lo.min(axis=0))) + 1e-9
        self._cell = max(2.0 * float(np.median(ext.max(axis=1))), span / 1024.0, 1e-6)
        self._origin = lo.min(axis=0)
        i0 = np.floor((lo - self._origin) / self._cell).astype(np.int64)
        i1 = np.floor((hi - self._origin) / self._cell).astype(np.int64)
        nx, ny = int(i1[:, 0].max()) + 1, int(i1[:, 1].max()) + 1
        self._shape = (nx, ny)
        cx, cy = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
        counts = cx * cy
        tid = np.repeat(np.arange(len(lo)), counts)  # every (face, cell) of each face's box
        local = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        cell = (i0[tid, 0] + local % cx[tid]) * ny + (i0[tid, 1] + local // cx[tid])
        order = np.argsort(cell, kind="stable")
        self._ids = tid[order]
        self._start = np.searchsorted(cell[order], np.arange(nx * ny + 1))

    def crossings(self, xyz: np.ndarray) -> tuple[int, int]:
        """``(signed, count)`` of the faces the upward ray from ``xyz`` crosses."""
        p = np.asarray(xyz, dtype=np.float64).reshape(3)
        xy = p[:2] + RAY_SHIFT_XY
        box = self._box  # rows: x lo, y lo, x hi, y hi, z hi
        if self._grid:
            g = np.floor((xy - self._origin) / self._cell).astype(np.int64)
            if g[0] < 0 or g[1] < 0 or g[0] >= self._shape[0] or g[1] >= self._shape[1]:
                return 0, 0
            k = int(g[0]) * self._shape[1] + int(g[1])
            ids = self._ids[self._start[k] : self._start[k + 1]]
            box = box[:, ids]
        x, y = float(xy[0]), float(xy[1])
        near = (box[4] > p[2]) & (box[0] <= x) & (box[2] >= x) & (box[1] <= y) & (box[3] >= y)
        ids = np.flatnonzero(near) if not self._grid else ids[near]
        if len(ids) == 0:
            return 0, 0
        a, b, c = self._a[ids], self._b[ids], self._c[ids]
        w0 = (b[:, 0] - xy[0]) * (c[:, 1] - xy[1]) - (b[:, 1] - xy[1]) * (c[:, 0] - xy[0])
        w1 = (c[:, 0] - xy[0]) * (a[:, 1] - xy[1]) - (c[:, 1] - xy[1]) * (a[:, 0] - xy[0])
        w2 = (a[:, 0] - xy[0]) * (b[:, 1] - xy[1]) - (a[:, 1] - xy[1]) * (b[:, 0] - xy[0])
        hit = ((w0 > 0) & (w1 > 0) & (w2 > 0)) | ((w0 < 0) & (w1 < 0) & (w2 < 0))
        if not np.any(hit):
            return 0, 0
        w = np.stack([w0, w1, w2], axis=1)[hit]
        bary = w / w.sum(axis=1, keepdims=True)
        z = bary[:, 0] * a[hit, 2] + bary[:, 1] * b[hit, 2] + bary[:, 2] * c[hit, 2]
        above = z > p[2]
        return int(self._sign[ids][hit][above].sum()), int(np.count_nonzero(above))


@numba.njit(cache=True, nogil=True)
def _faces_seen(
    v: np.ndarray, faces: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The faces a vertical ray can cross (those not seen edge-on from above): their
    corners ``a``, ``b``, ``c`` ``(k, 3)``, the sign of their normal's z, and their
    boxes as rows x lo, y lo, x hi, y hi, z hi ``(5, k)``."""
    n = faces.shape[0]
    area2 = np.empty(n)
    k = 0
    for t in range(n):
        a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
        area2[t] = (v[b, 0] - v[a, 0]) * (v[c, 1] - v[a, 1]) - (v[b, 1] - v[a, 1]) * (
            v[c, 0] - v[a, 0]
        )
        if area2[t] != 0.0:
            k += 1
    pa, pb, pc = np.empty((k, 3)), np.empty((k, 3)), np.empty((k, 3))
    sign = np.empty(k, dtype=np.int64)
    box = np.empty((5, k))
    j = 0
    for t in range(n):
        if area2[t] == 0.0:
            continue
        for d in range(3):
            x, y, z = v[faces[t, 0], d], v[faces[t, 1], d], v[faces[t, 2], d]
            pa[j, d], pb[j, d], pc[j, d] = x, y, z
            if d < 2:
                box[d, j] = min(min(x, y), z)
            box[2 + d, j] = max(max(x, y), z)
        sign[j] = 1 if area2[t] > 0.0 else -1
        j += 1
    return pa, pb, pc, sign, box


def is_inside(signed: int, count: int, closed: bool, orientation: float) -> bool:
    """The whole mesh's answer from its summed crossings (see the module docstring)."""
    return signed * orientation > 0 if closed else count % 2 == 1
