"""Is a point inside a closed triangle mesh? Vertical-ray winding numbers in numpy.

A mesh BVH only sees surfaces, so a sphere wholly inside a trunk touches
nothing. This module answers the missing question for the sphere's centre: it
casts the ray ``x, y = const, z -> +inf`` and sums the signed crossings (the
sign of each crossed face's normal z); a point is inside when that winding
number is positive (outward-oriented, possibly overlapping closed parts) or,
for meshes without consistent winding, when the crossing count is odd.
Triangles are binned by their xy bounding boxes so one query only looks at
the few faces above its grid cell.
"""

from __future__ import annotations

import numpy as np

from orchard.errors import InputError

# a fixed sub-nanometre shift of the ray so it does not run exactly through shared edges
_RAY_SHIFT_XY = np.array([3.14159e-10, 2.71828e-10])


def mesh_is_closed(faces: np.ndarray) -> tuple[bool, bool]:
    """``(watertight, winding_consistent)``: every edge in exactly two faces, once each way."""
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(f) == 0:
        return False, False
    n = int(f.max()) + 1
    a, b = f.reshape(-1), np.roll(f, -1, axis=1).reshape(-1)
    undirected = np.sort(np.minimum(a, b) * n + np.maximum(a, b))
    starts = np.flatnonzero(np.r_[True, undirected[1:] != undirected[:-1], True])
    watertight = bool(np.all(np.diff(starts) == 2))
    directed = np.sort(a * n + b)
    consistent = watertight and bool(np.all(directed[1:] != directed[:-1]))
    return watertight, consistent


class MeshInside:
    """Point-in-closed-mesh test; build once per scene, query many times."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, cell_m: float | None = None):
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        if len(f) and (f.min() < 0 or f.max() >= len(v)):
            raise InputError(f"mesh_faces index vertices 0..{len(v) - 1}, got {f.min()}..{f.max()}")
        self.watertight, self.winding_consistent = mesh_is_closed(f)
        tri = v[f]  # (f, 3, 3)
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
            c[:, 0] - a[:, 0]
        )
        keep = area2 != 0.0  # faces seen edge-on are never crossed by a vertical ray
        volume6 = float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) if len(f) else 0.0
        self._orient = 1.0 if volume6 >= 0.0 else -1.0
        self._a, self._b, self._c = a[keep], b[keep], c[keep]
        self._sign = np.sign(area2[keep]) * self._orient
        lo = tri[keep].min(axis=1)
        hi = tri[keep].max(axis=1)
        self._zmax = hi[:, 2]
        if len(lo) == 0:
            self._origin = np.zeros(2)
            self._cell = 1.0
            self._shape = (1, 1)
            self._start = np.zeros(2, dtype=np.int64)
            self._ids = np.zeros(0, dtype=np.int32)
            return
        ext = hi[:, :2] - lo[:, :2]
        if cell_m is None:
            span = float(np.max(lo[:, :2].max(axis=0) - lo[:, :2].min(axis=0))) + 1e-9
            cell_m = max(2.0 * float(np.median(ext.max(axis=1))), span / 1024.0, 1e-6)
        self._cell = float(cell_m)
        self._origin = lo[:, :2].min(axis=0)
        i0 = np.floor((lo[:, :2] - self._origin) / self._cell).astype(np.int64)
        i1 = np.floor((hi[:, :2] - self._origin) / self._cell).astype(np.int64)
        nx, ny = int(i1[:, 0].max()) + 1, int(i1[:, 1].max()) + 1
        self._shape = (nx, ny)
        # enumerate every (triangle, cell) pair of each triangle's bounding box
        cx, cy = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
        counts = cx * cy
        tid = np.repeat(np.arange(len(lo)), counts)
        local = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        gx = i0[tid, 0] + local % cx[tid]
        gy = i0[tid, 1] + local // cx[tid]
        cell = gx * ny + gy
        order = np.argsort(cell, kind="stable")
        self._ids = tid[order].astype(np.int32)
        self._start = np.searchsorted(cell[order], np.arange(nx * ny + 1))

    def _faces_under(self, xy: np.ndarray) -> np.ndarray:
        g = np.floor((xy - self._origin) / self._cell).astype(np.int64)
        if g[0] < 0 or g[1] < 0 or g[0] >= self._shape[0] or g[1] >= self._shape[1]:
            return self._ids[:0]
        k = int(g[0]) * self._shape[1] + int(g[1])
        return self._ids[self._start[k] : self._start[k + 1]]

    def winding(self, xyz: np.ndarray) -> int:
        """Signed crossings of the upward vertical ray from ``xyz`` (parity count if unoriented)."""
        p = np.asarray(xyz, dtype=np.float64).reshape(3)
        xy = p[:2] + _RAY_SHIFT_XY
        ids = self._faces_under(xy)
        if len(ids) == 0:
            return 0
        ids = ids[self._zmax[ids] > p[2]]
        if len(ids) == 0:
            return 0
        a, b, c = self._a[ids], self._b[ids], self._c[ids]
        w0 = (b[:, 0] - xy[0]) * (c[:, 1] - xy[1]) - (b[:, 1] - xy[1]) * (c[:, 0] - xy[0])
        w1 = (c[:, 0] - xy[0]) * (a[:, 1] - xy[1]) - (c[:, 1] - xy[1]) * (a[:, 0] - xy[0])
        w2 = (a[:, 0] - xy[0]) * (b[:, 1] - xy[1]) - (a[:, 1] - xy[1]) * (b[:, 0] - xy[0])
        pos = (w0 > 0) & (w1 > 0) & (w2 > 0)
        neg = (w0 < 0) & (w1 < 0) & (w2 < 0)
        hit = pos | neg
        if not np.any(hit):
            return 0
        w = np.stack([w0, w1, w2], axis=1)[hit]
        bary = w / w.sum(axis=1, keepdims=True)
        z = bary[:, 0] * a[hit, 2] + bary[:, 1] * b[hit, 2] + bary[:, 2] * c[hit, 2]
        above = z > p[2]
        if self.winding_consistent:
            return int(np.sum(self._sign[ids][hit][above]))
        return int(np.count_nonzero(above))

    def contains(self, xyz: np.ndarray) -> bool:
        """True when ``xyz`` lies inside the closed surface."""
        w = self.winding(xyz)
        return w > 0 if self.winding_consistent else w % 2 == 1
