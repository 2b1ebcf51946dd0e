"""Compiled exact distances between swept spheres and a triangle mesh (numba), with a
uniform grid of cells so a query looks only at the triangles near it.

A sphere of radius ``r`` swept along a segment touches a triangle exactly when the
distance between the segment and the triangle is at most ``r``. That distance is 0
when the segment crosses the triangle, else the smallest of the distances from the
segment's two ends to the triangle and from the segment to the triangle's three edges
(two convex sets that do not meet are closest at a boundary point of one of them).

Every triangle is filed in each cell its bounding box meets once grown by the largest
radius asked about (plus a hair, so floating-point rounding at cell borders cannot
lose it): a triangle within ``r`` of a point of the segment is then filed in the cell
holding that point, and a query walks only the cells its segment passes through
(Amanatides and Woo's traversal). A triangle filed in several cells is tested once per
query. Numbers are float64 and loops run in a fixed order, so answers do not depend on
the machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from orchard.collision.kernels import _seg_seg_dist2

MIN_CELL_M = 0.02  # smallest grid cell edge
BORDER_M = 1e-6  # extra growth of each triangle's box against rounding at cell borders
MAX_CELLS = 8_000_000  # a larger grid gets larger cells


@numba.njit(cache=True, nogil=True)
def _point_triangle_dist2(px: float, py: float, pz: float, tri: np.ndarray, t: int) -> float:
    """Squared distance from point ``p`` to triangle ``tri[t]`` (Ericson 5.1.5)."""
    ax, ay, az = tri[t, 0, 0], tri[t, 0, 1], tri[t, 0, 2]
    bx, by, bz = tri[t, 1, 0], tri[t, 1, 1], tri[t, 1, 2]
    cx, cy, cz = tri[t, 2, 0], tri[t, 2, 1], tri[t, 2, 2]
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        qx, qy, qz = ax, ay, az
    else:
        bpx, bpy, bpz = px - bx, py - by, pz - bz
        d3 = abx * bpx + aby * bpy + abz * bpz
        d4 = acx * bpx + acy * bpy + acz * bpz
        cpx, cpy, cpz = px - cx, py - cy, pz - cz
        d5 = abx * cpx + aby * cpy + abz * cpz
        d6 = acx * cpx + acy * cpy + acz * cpz
        vc = d1 * d4 - d3 * d2
        vb = d5 * d2 - d1 * d6
        va = d3 * d6 - d5 * d4
        if d3 >= 0.0 and d4 <= d3:
            qx, qy, qz = bx, by, bz
        elif d6 >= 0.0 and d5 <= d6:
            qx, qy, qz = cx, cy, cz
        elif vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:  # edge ab (a point when a == b)
            v = d1 / (d1 - d3) if d1 != d3 else 0.0
            qx, qy, qz = ax + v * abx, ay + v * aby, az + v * abz
        elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:  # edge ac
            w = d2 / (d2 - d6) if d2 != d6 else 0.0
            qx, qy, qz = ax + w * acx, ay + w * acy, az + w * acz
        elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:  # edge bc
            den = (d4 - d3) + (d5 - d6)
            w = (d4 - d3) / den if den != 0.0 else 0.0
            qx, qy, qz = bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz)
        else:
            denom = va + vb + vc
            if denom == 0.0:  # a degenerate (zero-area) triangle: its edges decide
                return np.inf
            v = vb / denom
            w = vc / denom
            qx = ax + abx * v + acx * w
            qy = ay + aby * v + acy * w
            qz = az + abz * v + acz * w
    dx, dy, dz = px - qx, py - qy, pz - qz
    return dx * dx + dy * dy + dz * dz


@numba.njit(cache=True, nogil=True)
def _segment_crosses(
    px: float, py: float, pz: float, qx: float, qy: float, qz: float, tri: np.ndarray, t: int
) -> bool:
    """The closed segment ``p -> q`` meets the triangle ``tri[t]`` (signed volumes)."""
    ax, ay, az = tri[t, 0, 0], tri[t, 0, 1], tri[t, 0, 2]
    bx, by, bz = tri[t, 1, 0], tri[t, 1, 1], tri[t, 1, 2]
    cx, cy, cz = tri[t, 2, 0], tri[t, 2, 1], tri[t, 2, 2]
    nx = (by - ay) * (cz - az) - (bz - az) * (cy - ay)
    ny = (bz - az) * (cx - ax) - (bx - ax) * (cz - az)
    nz = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    sp = nx * (px - ax) + ny * (py - ay) + nz * (pz - az)
    sq = nx * (qx - ax) + ny * (qy - ay) + nz * (qz - az)
    if (sp > 0.0 and sq > 0.0) or (sp < 0.0 and sq < 0.0) or sp == sq:
        return False  # both ends on one side, or the segment lies in the plane
    f = sp / (sp - sq)
    xx, xy, xz = px + f * (qx - px), py + f * (qy - py), pz + f * (qz - pz)
    # the crossing point inside the triangle: same side of all three edges
    e0 = (
        nx * ((by - ay) * (xz - az) - (bz - az) * (xy - ay))
        + ny * ((bz - az) * (xx - ax) - (bx - ax) * (xz - az))
        + nz * ((bx - ax) * (xy - ay) - (by - ay) * (xx - ax))
    )
    e1 = (
        nx * ((cy - by) * (xz - bz) - (cz - bz) * (xy - by))
        + ny * ((cz - bz) * (xx - bx) - (cx - bx) * (xz - bz))
        + nz * ((cx - bx) * (xy - by) - (cy - by) * (xx - bx))
    )
    e2 = (
        nx * ((ay - cy) * (xz - cz) - (az - cz) * (xy - cy))
        + ny * ((az - cz) * (xx - cx) - (ax - cx) * (xz - cz))
        + nz * ((ax - cx) * (xy - cy) - (ay - cy) * (xx - cx))
    )
    return (e0 >= 0.0 and e1 >= 0.0 and e2 >= 0.0) or (e0 <= 0.0 and e1 <= 0.0 and e2 <= 0.0)


@numba.njit(cache=True, nogil=True)
def segment_triangle_dist2(
    px: float, py: float, pz: float, qx: float, qy: float, qz: float, tri: np.ndarray, t: int
) -> float:
    """Squared distance between the segment ``p -> q`` and the triangle ``tri[t]``."""
    if _segment_crosses(px, py, pz, qx, qy, qz, tri, t):
        return 0.0
    d = min(_point_triangle_dist2(px, py, pz, tri, t), _point_triangle_dist2(qx, qy, qz, tri, t))
    for e in range(3):
        u, v = e, (e + 1) % 3
        d = min(
            d,
            _seg_seg_dist2(
                px, py, pz, qx, qy, qz,
                tri[t, u, 0], tri[t, u, 1], tri[t, u, 2], tri[t, v, 0], tri[t, v, 1], tri[t, v, 2],
            ),
        )  # fmt: skip
    return d


@dataclass(frozen=True, eq=False)
class TriangleGrid:
    """Triangles filed in the cells of a uniform grid (CSR: ``start``/``items``)."""

    tri: np.ndarray  # (f, 3, 3)
    centre: np.ndarray  # (f, 3) bounding-sphere centres
    radius: np.ndarray  # (f,) bounding-sphere radii
    origin: np.ndarray  # (3,)
    cell_m: float
    shape: np.ndarray  # (3,) int64
    start: np.ndarray  # (cells + 1,) int64
    items: np.ndarray  # triangle indices, by cell
    grow_m: float  # the radius the filing allows for


def triangle_grid(tri: np.ndarray, grow_m: float, cell_m: float | None = None) -> TriangleGrid:
    """File ``tri`` ``(f, 3, 3)`` in a grid for queries of radius up to ``grow_m``.

    Cells default to ``grow_m`` a side (at least :data:`MIN_CELL_M`): a query walks about
    ``length / cell`` cells, each holding the triangles within ``grow_m`` of it, and
    for small triangles that work is least near a cell of half the grown box, which
    is about ``grow_m``. So a grid serves one radius best: keep one per radius asked."""
    tri = np.ascontiguousarray(np.asarray(tri, dtype=np.float64).reshape(-1, 3, 3))
    pad = float(grow_m) + BORDER_M
    lo, hi, centre, radius = _boxes(tri, pad)
    origin = lo.min(axis=0) if len(tri) else np.zeros(3)
    top = hi.max(axis=0) if len(tri) else np.ones(3)
    h = max(MIN_CELL_M, pad if cell_m is None else float(cell_m))
    while np.prod(np.floor((top - origin) / h) + 1) > MAX_CELLS:
        h *= 1.25
    shape = (np.floor((top - origin) / h) + 1).astype(np.int64)
    start, items = _file(lo, hi, origin, h, shape)
    return TriangleGrid(tri, centre, radius, origin, h, shape, start, items, float(grow_m))


@numba.njit(cache=True, nogil=True)
def _boxes(tri: np.ndarray, pad: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per triangle: its box grown by ``pad`` (``lo``, ``hi``), its centroid and the
    radius of the sphere about the centroid through its farthest corner."""
    f = tri.shape[0]
    lo = np.empty((f, 3))
    hi = np.empty((f, 3))
    centre = np.empty((f, 3))
    radius = np.empty(f)
    for t in range(f):
        for k in range(3):
            a, b, c = tri[t, 0, k], tri[t, 1, k], tri[t, 2, k]
            lo[t, k] = min(min(a, b), c) - pad
            hi[t, k] = max(max(a, b), c) + pad
            centre[t, k] = (a + b + c) / 3.0
        far = 0.0
        for j in range(3):
            dx = tri[t, j, 0] - centre[t, 0]
            dy = tri[t, j, 1] - centre[t, 1]
            dz = tri[t, j, 2] - centre[t, 2]
            far = max(far, dx * dx + dy * dy + dz * dz)
        radius[t] = np.sqrt(far)
    return lo, hi, centre, radius


@numba.njit(cache=True, nogil=True)
def _cell_floor(v: float, origin: float, h: float) -> int:
    return int(np.floor((v - origin) / h))


@numba.njit(cache=True, nogil=True)
def _file(
    lo: np.ndarray, hi: np.ndarray, origin: np.ndarray, h: float, shape: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Every triangle filed in each cell its box ``lo..hi`` meets (CSR by cell)."""
    n_cells = shape[0] * shape[1] * shape[2]
    f = lo.shape[0]
    i0 = np.empty((f, 3), dtype=np.int64)
    i1 = np.empty((f, 3), dtype=np.int64)
    for t in range(f):
        for k in range(3):
            i0[t, k] = _cell_floor(lo[t, k], origin[k], h)
            i1[t, k] = min(_cell_floor(hi[t, k], origin[k], h), shape[k] - 1)
    count = np.zeros(n_cells + 1, dtype=np.int64)
    for t in range(f):
        for x in range(i0[t, 0], i1[t, 0] + 1):
            for y in range(i0[t, 1], i1[t, 1] + 1):
                for z in range(i0[t, 2], i1[t, 2] + 1):
                    count[(x * shape[1] + y) * shape[2] + z + 1] += 1
    for c in range(n_cells):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    items = np.empty(count[-1], dtype=np.int64)
    for t in range(f):
        for x in range(i0[t, 0], i1[t, 0] + 1):
            for y in range(i0[t, 1], i1[t, 1] + 1):
                for z in range(i0[t, 2], i1[t, 2] + 1):
                    c = (x * shape[1] + y) * shape[2] + z
                    items[fill[c]] = t
                    fill[c] += 1
    return count, items


@numba.njit(cache=True, nogil=True)
def _cell_of(v: float, origin: float, h: float, n: int) -> int:
    return min(max(int(np.floor((v - origin) / h)), 0), n - 1)


EARLY, EXACT = 0, 1  # what a walk along a segment computes (see _test_cell)


@numba.njit(cache=True, nogil=True)
def _test_cell(
    c: int,
    px: float, py: float, pz: float, qx: float, qy: float, qz: float,
    lim2: float, best: float, mode: int, seen: np.ndarray, stamp: int,
    tri: np.ndarray, centre: np.ndarray, radius: np.ndarray, start: np.ndarray, items: np.ndarray,
) -> float:  # fmt: skip
    """``best`` lowered by the squared distances from the segment to the cell's triangles
    not yet seen by this query. ``EARLY``: stopping at the first at most ``lim2`` and
    skipping triangles that cannot come within ``lim2``. ``EXACT``: without stopping,
    skipping only triangles that cannot come below ``best``."""
    ux, uy, uz = qx - px, qy - py, qz - pz
    uu = ux * ux + uy * uy + uz * uz
    for k in range(start[c], start[c + 1]):
        t = items[k]
        if seen[t] == stamp:
            continue
        seen[t] = stamp
        # bounding sphere of the triangle against the segment first
        wx, wy, wz = centre[t, 0] - px, centre[t, 1] - py, centre[t, 2] - pz
        f = (wx * ux + wy * uy + wz * uz) / uu if uu > 0.0 else 0.0
        f = min(max(f, 0.0), 1.0)
        ex, ey, ez = wx - f * ux, wy - f * uy, wz - f * uz
        e2 = ex * ex + ey * ey + ez * ez
        reach = np.sqrt(best if mode == EXACT else lim2) + radius[t]
        if e2 > reach * reach:
            continue
        d2 = segment_triangle_dist2(px, py, pz, qx, qy, qz, tri, t)
        if d2 < best:
            best = d2
            if best <= lim2 and mode == EARLY:
                return best
    return best


@numba.njit(cache=True, nogil=True)
def _segment_dist2(
    px: float, py: float, pz: float, qx: float, qy: float, qz: float,
    lim2: float, mode: int, seen: np.ndarray, stamp: int,
    tri: np.ndarray, centre: np.ndarray, radius: np.ndarray, origin: np.ndarray, h: float,
    shape: np.ndarray, start: np.ndarray, items: np.ndarray,
) -> float:  # fmt: skip
    """The least squared distance from the segment ``p -> q`` to the triangles filed in
    the cells it passes through, as :func:`_test_cell` finds it in ``mode``: ``EARLY``
    from ``inf``, stopping once at most ``lim2``; ``EXACT`` the least below ``lim2``,
    else ``lim2``."""
    best = lim2 if mode == EXACT else np.inf
    nx, ny, nz = shape[0], shape[1], shape[2]
    # clip the segment to the grid box; outside it there is no triangle near
    t0, t1 = 0.0, 1.0
    p = (px, py, pz)
    d = (qx - px, qy - py, qz - pz)
    lo = (origin[0], origin[1], origin[2])
    hi = (origin[0] + nx * h, origin[1] + ny * h, origin[2] + nz * h)
    for a in range(3):
        if d[a] == 0.0:
            if p[a] < lo[a] or p[a] > hi[a]:
                return best
        else:
            ta, tb = (lo[a] - p[a]) / d[a], (hi[a] - p[a]) / d[a]
            if ta > tb:
                ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
    if t0 > t1:
        return best
    sx, sy, sz = px + t0 * d[0], py + t0 * d[1], pz + t0 * d[2]
    ix, iy, iz = _cell_of(sx, lo[0], h, nx), _cell_of(sy, lo[1], h, ny), _cell_of(sz, lo[2], h, nz)
    # Amanatides-Woo traversal from t0 to t1
    step = [0, 0, 0]
    t_max = [np.inf, np.inf, np.inf]
    t_delta = [np.inf, np.inf, np.inf]
    cell = [ix, iy, iz]
    for a in range(3):
        if d[a] > 0.0:
            step[a] = 1
            t_max[a] = (lo[a] + (cell[a] + 1) * h - p[a]) / d[a]
            t_delta[a] = h / d[a]
        elif d[a] < 0.0:
            step[a] = -1
            t_max[a] = (lo[a] + cell[a] * h - p[a]) / d[a]
            t_delta[a] = -h / d[a]
    n = (nx, ny, nz)
    while True:
        c = (cell[0] * ny + cell[1]) * nz + cell[2]
        best = _test_cell(
            c, px, py, pz, qx, qy, qz, lim2, best, mode, seen, stamp, tri, centre, radius,
            start, items,
        )  # fmt: skip
        if best == 0.0 or (best <= lim2 and mode == EARLY):
            break
        a = 0
        if t_max[1] < t_max[a]:
            a = 1
        if t_max[2] < t_max[a]:
            a = 2
        if t_max[a] > t1:
            break
        cell[a] += step[a]
        if cell[a] < 0 or cell[a] >= n[a]:
            break
        t_max[a] += t_delta[a]
    return best


@numba.njit(cache=True, nogil=True)
def _segments_d2(
    seg_a: np.ndarray, seg_b: np.ndarray, lim2: float, mode: int,
    tri: np.ndarray, centre: np.ndarray, radius: np.ndarray, origin: np.ndarray, h: float,
    shape: np.ndarray, start: np.ndarray, items: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """:func:`_segment_dist2` of every segment ``seg_a[i] -> seg_b[i]``."""
    n = seg_a.shape[0]
    out = np.empty(n, dtype=np.float64)
    seen = np.full(tri.shape[0], -1, dtype=np.int64)
    for i in range(n):
        out[i] = _segment_dist2(
            seg_a[i, 0], seg_a[i, 1], seg_a[i, 2], seg_b[i, 0], seg_b[i, 1], seg_b[i, 2],
            lim2, mode, seen, i, tri, centre, radius, origin, h, shape, start, items,
        )  # fmt: skip
    return out


def _walk(grid: TriangleGrid, a: np.ndarray, b: np.ndarray, lim2: float, mode: int) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, 3))
    b = np.ascontiguousarray(np.asarray(b, dtype=np.float64).reshape(-1, 3))
    return _segments_d2(
        a, b, float(lim2), mode, grid.tri, grid.centre, grid.radius,
        grid.origin, grid.cell_m, grid.shape, grid.start, grid.items,
    )  # fmt: skip


def sweep_states(
    grid: TriangleGrid, a: np.ndarray, b: np.ndarray, radius_m: float, margin_m: float
) -> np.ndarray:
    """Per sweep ``a[i] -> b[i]`` of a sphere of ``radius_m`` (at most the grid's
    ``grow_m``): 1 when its distance to the mesh exceeds ``radius_m + margin_m``
    (certainly clear), 0 when it is below ``radius_m - margin_m`` (certainly touching),
    -1 in between (for an exact checker to decide)."""
    if radius_m > grid.grow_m:
        raise ValueError(f"radius {radius_m!r} m exceeds the grid's {grid.grow_m!r} m")
    if len(grid.tri) == 0:
        return np.ones(len(np.asarray(a).reshape(-1, 3)), dtype=np.int8)
    clear2 = (radius_m + margin_m) ** 2
    touch = max(radius_m - margin_m, 0.0)
    return _states(_walk(grid, a, b, clear2, EARLY), clear2, touch * touch, touch > 0.0)


@numba.njit(cache=True, nogil=True)
def _states(d2: np.ndarray, clear2: float, touch2: float, can_touch: bool) -> np.ndarray:
    out = np.empty(d2.shape[0], dtype=np.int8)
    for i in range(d2.shape[0]):
        if d2[i] > clear2:
            out[i] = 1
        elif can_touch and d2[i] < touch2:
            out[i] = 0
        else:
            out[i] = -1
    return out


class TriangleGrids:
    """One mesh's triangles with a grid per sweep radius asked (built on first use), so
    every radius walks a grid filed for it; one instance serves every checker of a tree.
    ``states(a, b, radius_m)``: :func:`sweep_states` with this object's margin."""

    def __init__(self, triangles: np.ndarray, margin_m: float) -> None:
        self.triangles = np.ascontiguousarray(
            np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
        )
        self.margin_m = float(margin_m)
        self._grids: dict[float, TriangleGrid] = {}

    @classmethod
    def of_mesh(cls, vertices: np.ndarray, faces: np.ndarray, margin_m: float) -> TriangleGrids:
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        return cls(v[f], margin_m)

    def states(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> np.ndarray:
        r = float(radius_m)
        grid = self._grids.get(r)
        if grid is None:
            grid = self._grids[r] = triangle_grid(self.triangles, r + self.margin_m)
        return sweep_states(grid, a, b, r, self.margin_m)


def segment_distances(grid: TriangleGrid, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per segment ``a[i] -> b[i]``: its exact distance to the mesh (0 when it crosses a
    triangle) when that is below the grid's ``grow_m``, else ``inf``."""
    if len(grid.tri) == 0:
        return np.full(len(np.asarray(a).reshape(-1, 3)), np.inf)
    cap2 = float(grid.grow_m) ** 2
    d2 = _walk(grid, a, b, cap2, EXACT)
    return np.where(d2 < cap2, np.sqrt(d2), np.inf)
