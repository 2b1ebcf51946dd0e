"""The reach oracle: which shoulder positions are free, and which arm approaches are clear,
for many candidate positions at once.

Wood comes as capsules (procedural trees, and the branches of any tree given as
capsules) and/or a triangle mesh (loaded trees).

* Capsules are answered exactly by compiled segment-to-segment distances
  (:mod:`orchard.collision.kernels`), with a safety margin of :data:`MARGIN_M` so that
  the oracle never calls clear what FCL calls touching.
* A mesh is screened conservatively: its surface is sampled densely
  (:class:`SurfaceSamples`, every surface point within ``cover_m`` of a sample), and
  lower and upper bounds on a point's distance to the surface come from a distance
  field (:class:`DistanceField`) over the region the queries lie in, or from a k-d
  tree of the samples elsewhere. A query is *clear* when the lower bounds prove a gap
  (segments by sphere tracing), *blocked* when an upper bound proves a contact
  (probes past where tracing stops), and otherwise *uncertain*: FCL decides those one
  by one.

``True`` always means certainly free or clear; the plan then confirms every position
and approach it uses with FCL (:mod:`orchard.reach.confirm`).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.spatial import cKDTree

from orchard.collision import FclScene, MeshInside
from orchard.collision.kernels import capsule_boxes, reach_matrix, segments_clear
from orchard.collision.reach import approach_ends

MARGIN_M = 1e-5  # the oracle's capsule answers keep this much more gap than FCL needs
SURFACE_COVER_M = 0.02  # mesh screen: every surface point within this of a sample
TRACE_STEPS = 24  # sphere-tracing steps per mesh query before FCL decides
FIELD_VOXEL_M = 0.015  # voxel of the mesh distance field
FIELD_MAX_VOXELS = 6_000_000  # a larger field is built with coarser voxels
PROBE_M = 0.01  # spacing of the points that look for a certain contact past a stop
TRACE_CAP_M = 0.3  # sphere tracing looks for samples this far at the most (a longer step
# gains little and costs the k-d tree a wider search)
CHUNK = 2048  # segments checked together against the capsules near them


def _grid_samples(tri: np.ndarray, cover_m: float) -> np.ndarray:
    """Points of each triangle of ``tri`` ``(f, 3, 3)`` such that every point of it lies
    within ``cover_m`` of one, by the cheaper of two grids per face:

    * a barycentric grid of ``n = ceil(longest edge / cover_m)`` steps a side: its
      sub-triangles have edges of at most ``cover_m`` and all three corners sampled, so
      any point is within ``cover_m`` of a corner; ``(n + 1)(n + 2) / 2`` points, which
      grows with the square of the longest edge even for a sliver;
    * strips across the face, parallel to its shortest edge ``BC``: levels ``i / n`` of
      the way from the opposite vertex ``A`` (``n = ceil(longest leg / s)``, ``s =
      cover_m / 1.5``), each level's segment sampled every ``s`` at most, ends
      included. A point between two levels is within one level's step along the legs,
      at most ``s``, of the farther level's segment (the distance to a segment is convex,
      so its largest value over the strip is at a corner), and every point of that
      segment is within ``s / 2`` of a sample: ``1.5 s = cover_m`` in all. A long thin
      face (a trellis wire, a scanned branch) needs points in proportion to its length.
    """
    if len(tri) == 0:
        return np.zeros((0, 3))
    edge = np.stack([tri[:, 2] - tri[:, 1], tri[:, 0] - tri[:, 2], tri[:, 1] - tri[:, 0]], 1)
    length = np.sqrt(np.einsum("fki,fki->fk", edge, edge))  # edge k lies opposite vertex k
    n_bary = np.maximum(1, np.ceil(length.max(axis=1) / cover_m)).astype(np.int64)
    cost_bary = (n_bary + 1) * (n_bary + 2) // 2
    step = cover_m / 1.5
    a_idx = np.argmin(length, axis=1)  # A: the vertex opposite the shortest edge
    rows = np.arange(len(tri))
    short = length[rows, a_idx]
    legs = np.maximum(length[rows, (a_idx + 1) % 3], length[rows, (a_idx + 2) % 3])
    n_strip = np.maximum(1, np.ceil(legs / step)).astype(np.int64)
    # levels i = 0..n: ceil(i / n * short / step) + 1 points each; bounded above by this
    cost_strip = (n_strip + 1) * (np.ceil(short / step).astype(np.int64) + 1)
    parts = []
    bary = cost_bary <= cost_strip
    for n in np.unique(n_bary[bary]):
        sel = tri[bary & (n_bary == n)]
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = (i + j) <= n
        u, w = i[keep] / n, j[keep] / n
        weights = np.stack([1.0 - u - w, u, w], axis=1)  # (q, 3)
        parts.append(np.einsum("qk,fki->fqi", weights, sel).reshape(-1, 3))
    strip = np.flatnonzero(~bary)
    if len(strip):
        a = tri[strip, a_idx[strip]]
        b = tri[strip, (a_idx[strip] + 1) % 3]
        c = tri[strip, (a_idx[strip] + 2) % 3]
        n = n_strip[strip]
        face = np.repeat(np.arange(len(strip)), n + 1)
        level = np.arange(int((n + 1).sum())) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)
        frac = level / n[face]
        m = np.ceil(frac * short[strip][face] / step).astype(np.int64)
        owner = np.repeat(np.arange(len(face)), m + 1)
        k = np.arange(int((m + 1).sum())) - np.repeat(np.cumsum(m + 1) - (m + 1), m + 1)
        t = np.where(m[owner] > 0, k / np.maximum(m[owner], 1), 0.0)
        f, lv = face[owner], frac[owner]
        start = a[f] + lv[:, None] * (b[f] - a[f])
        end = a[f] + lv[:, None] * (c[f] - a[f])
        parts.append(start + t[:, None] * (end - start))
    return np.vstack(parts) if parts else np.zeros((0, 3))


class SurfaceSamples:
    """Points on a triangle mesh such that every surface point lies within ``cover_m``
    of one of them (:func:`_grid_samples` on each face)."""

    def __init__(
        self,
        vertices: np.ndarray,
        faces: np.ndarray,
        cover_m: float,
        region: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        self.points = np.unique(np.vstack([v, _grid_samples(v[f], cover_m)]), axis=0)
        self.cover_m = float(cover_m)
        self.tree = cKDTree(self.points)
        # over ``region`` (where queries are expected) a distance field answers them
        self.field = (
            None if region is None else DistanceField(self.points, *region, pad_m=TRACE_CAP_M)
        )

    def distance(self, xyz: np.ndarray, cap_m: float = np.inf) -> np.ndarray:
        """Distance to the nearest sample, capped at ``cap_m``: an upper bound on the
        distance to the surface (below the cap), and at most ``cover_m`` more than it.
        The cap prunes the search; a capped answer still bounds the distance below."""
        d, _ = self.tree.query(
            np.asarray(xyz, dtype=np.float64).reshape(-1, 3), distance_upper_bound=cap_m
        )
        return np.minimum(np.asarray(d, dtype=np.float64), cap_m)

    def bounds(self, xyz: np.ndarray, cap_m: float) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)``: ``lower <= distance to the surface <= upper`` for each point
        (``lower`` at most ``cap_m``; ``upper`` may be ``cap_m`` when no sample is near).
        From the distance field where one covers the point, else from the k-d tree."""
        x = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
        lower = np.empty(len(x))
        upper = np.empty(len(x))
        inside = self.field.covers(x) if self.field is not None else np.zeros(len(x), bool)
        if inside.any():
            assert self.field is not None
            lo, up = self.field.bounds(x[inside], cap_m)
            lower[inside], upper[inside] = lo - self.cover_m, up
        if not inside.all():
            d = self.distance(x[~inside], cap_m)
            lower[~inside], upper[~inside] = d - self.cover_m, d
        return lower, upper


class DistanceField:
    """Distances from voxel centres to the nearest voxel holding a surface sample
    (``scipy.ndimage.distance_transform_edt``), over a query box padded by ``pad_m``.

    For a point ``x`` in voxel ``v`` and the nearest sample ``s`` (in voxel ``u``):
    ``|x - s| <= EDT(v) + h sqrt(3)``, and every sample in the padded grid is at least
    ``EDT(v) - h sqrt(3)`` away; samples outside the grid are farther than ``pad_m``
    from the query box. So ``min(EDT - h sqrt(3), pad)`` bounds the distance to the
    samples from below and ``EDT + h sqrt(3)`` from above (when below the pad).
    """

    def __init__(self, samples: np.ndarray, lo: np.ndarray, hi: np.ndarray, pad_m: float):
        self.query_lo = np.asarray(lo, dtype=np.float64).reshape(3)
        self.query_hi = np.asarray(hi, dtype=np.float64).reshape(3)
        self.pad_m = float(pad_m)
        g_lo, g_hi = self.query_lo - pad_m, self.query_hi + pad_m
        h = FIELD_VOXEL_M
        while np.prod(np.ceil((g_hi - g_lo) / h)) > FIELD_MAX_VOXELS:
            h *= 1.25
        self.h = h
        self.origin = g_lo
        shape = np.maximum(1, np.ceil((g_hi - g_lo) / h)).astype(np.int64)
        occupied = np.zeros(tuple(int(v) for v in shape), dtype=bool)
        idx = np.floor((samples - g_lo) / h).astype(np.int64)
        keep = np.all((idx >= 0) & (idx < shape), axis=1)
        occupied[tuple(idx[keep].T)] = True
        self.shape = shape
        self.slack = h * np.sqrt(3.0)
        if occupied.any():
            self.edt = np.asarray(distance_transform_edt(~occupied, sampling=h), np.float32)
        else:
            self.edt = np.full(occupied.shape, np.inf, dtype=np.float32)

    def covers(self, x: np.ndarray) -> np.ndarray:
        return np.all((x >= self.query_lo) & (x <= self.query_hi), axis=1)

    def bounds(self, x: np.ndarray, cap_m: float) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` bounds on the distance to the nearest sample (points inside
        the query box only)."""
        idx = np.clip(np.floor((x - self.origin) / self.h).astype(np.int64), 0, self.shape - 1)
        e = self.edt[idx[:, 0], idx[:, 1], idx[:, 2]].astype(np.float64)
        lower = np.minimum(np.minimum(e - self.slack, self.pad_m), cap_m)
        upper = np.where(e + self.slack < self.pad_m, e + self.slack, np.inf)
        return lower, upper


class ReachOracle:
    """Batched free-position and clear-approach answers for one tree's wood.

    ``scene`` is the exact FCL scene of the same wood (shoulder sphere radius
    ``scene.sphere_radius_m``); it decides what the mesh screen leaves uncertain.
    """

    def __init__(
        self,
        capsule_p0: np.ndarray,
        capsule_p1: np.ndarray,
        capsule_radius_m: np.ndarray,
        mesh_vertices: np.ndarray | None,
        mesh_faces: np.ndarray | None,
        scene: FclScene,
        *,
        arm_radius_m: float,
        stop_m: float,
        region: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        self.p0 = np.ascontiguousarray(np.asarray(capsule_p0, dtype=np.float64).reshape(-1, 3))
        self.p1 = np.ascontiguousarray(np.asarray(capsule_p1, dtype=np.float64).reshape(-1, 3))
        self.r = np.ascontiguousarray(np.asarray(capsule_radius_m, dtype=np.float64).reshape(-1))
        self.lo, self.hi = capsule_boxes(self.p0, self.p1, self.r)
        self.scene = scene
        self.shoulder_radius_m = float(scene.sphere_radius_m)
        self.arm_radius_m = float(arm_radius_m)
        self.stop_m = float(stop_m)
        has_mesh = mesh_faces is not None and len(mesh_faces) > 0
        self.surface = (
            SurfaceSamples(mesh_vertices, mesh_faces, SURFACE_COVER_M, region)  # type: ignore[arg-type]
            if has_mesh
            else None
        )
        self.inside = (
            MeshInside(mesh_vertices, mesh_faces)  # type: ignore[arg-type]
            if has_mesh and scene.mesh_inside_test
            else None
        )
        self.n_fcl = 0  # queries the screen left to FCL

    # -- capsules -------------------------------------------------------------------
    def _capsules_clear(self, a: np.ndarray, b: np.ndarray, radius_m: np.ndarray) -> np.ndarray:
        """Per segment: clear of every capsule by more than its radius plus the margin.
        Segments go in chunks of nearby ones (sorted along x), each chunk against only
        the capsules whose boxes meet the chunk's box."""
        out = np.ones(len(a), dtype=bool)
        if len(self.p0) == 0 or len(a) == 0:
            return out
        order = np.argsort(np.minimum(a[:, 0], b[:, 0]), kind="stable")
        for start in range(0, len(order), CHUNK):
            idx = order[start : start + CHUNK]
            sa, sb, sr = a[idx], b[idx], radius_m[idx] + MARGIN_M
            reach = float(np.max(sr))
            lo = np.minimum(sa.min(axis=0), sb.min(axis=0)) - reach
            hi = np.maximum(sa.max(axis=0), sb.max(axis=0)) + reach
            k = np.flatnonzero(np.all((self.hi >= lo) & (self.lo <= hi), axis=1))
            if len(k) == 0:
                continue
            out[idx] = segments_clear(
                np.ascontiguousarray(sa),
                np.ascontiguousarray(sb),
                np.ascontiguousarray(sr),
                np.ascontiguousarray(self.p0[k]),
                np.ascontiguousarray(self.p1[k]),
                np.ascontiguousarray(self.r[k]),
                np.ascontiguousarray(self.lo[k]),
                np.ascontiguousarray(self.hi[k]),
            )
        return out

    # -- mesh ------------------------------------------------------------------------
    def _mesh_state(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> np.ndarray:
        """Per segment: 1 clear, 0 blocked, -1 uncertain (sphere tracing on the samples)."""
        assert self.surface is not None
        n = len(a)
        state = np.full(n, -1, dtype=np.int8)
        seg = b - a
        length = np.sqrt(np.einsum("ij,ij->i", seg, seg))
        t = np.zeros(n)
        active = np.arange(n)
        for _ in range(TRACE_STEPS):
            if len(active) == 0:
                break
            frac = np.where(length[active] > 0, t[active] / np.maximum(length[active], 1e-300), 0)
            x = a[active] + seg[active] * frac[:, None]
            lower, upper = self.surface.bounds(x, TRACE_CAP_M)
            hit = upper <= radius_m
            state[active[hit]] = 0
            step = lower - radius_m - MARGIN_M
            stuck = ~hit & (step <= 1e-4)
            go = ~hit & ~stuck
            t[active[go]] += step[go]
            done = go & (t[active] >= length[active])
            state[active[done]] = 1
            active = active[go & ~done]
        self._probe_blocked(a, seg, length, t, state, radius_m)
        return state

    def _probe_blocked(
        self,
        a: np.ndarray,
        seg: np.ndarray,
        length: np.ndarray,
        t: np.ndarray,
        state: np.ndarray,
        radius_m: float,
    ) -> None:
        """Tracing stops near the surface without a verdict. From there on, points every
        ``PROBE_M`` along the segment: one within ``radius_m`` of a surface sample (a
        point of the surface) proves the segment blocked."""
        assert self.surface is not None
        open_ = np.flatnonzero(state == -1)
        if len(open_) == 0:
            return
        left = np.maximum(length[open_] - t[open_], 0.0)
        counts = np.ceil(left / PROBE_M).astype(np.int64) + 1
        owner = np.repeat(np.arange(len(open_)), counts)
        step = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        along = np.minimum(t[open_][owner] + step * PROBE_M, length[open_][owner])
        frac = np.where(
            length[open_][owner] > 0, along / np.maximum(length[open_][owner], 1e-300), 0
        )
        x = a[open_][owner] + seg[open_][owner] * frac[:, None]
        _, upper = self.surface.bounds(x, TRACE_CAP_M)
        hit = np.zeros(len(open_), dtype=bool)
        hit[owner[upper <= radius_m]] = True
        state[open_[hit]] = 0

    # -- public ---------------------------------------------------------------------
    def free_points(self, xyz: np.ndarray) -> np.ndarray:
        """``(m,)`` bools: the shoulder sphere at ``xyz[i]`` is certainly clear of wood."""
        p = np.ascontiguousarray(np.asarray(xyz, dtype=np.float64).reshape(-1, 3))
        out = self._capsules_clear(p, p, np.full(len(p), self.shoulder_radius_m))
        if self.surface is not None:
            idx = np.flatnonzero(out)
            state = self._mesh_state(p[idx], p[idx], self.shoulder_radius_m)
            for k in np.flatnonzero(state == -1):
                self.n_fcl += 1
                state[k] = 1 if self.scene.point_free(p[idx[k]]) else 0
            ok = state == 1
            if self.inside is not None:
                for k in np.flatnonzero(ok):
                    ok[k] = not self.inside.contains(p[idx[k]])
            out[idx] = ok
        return out

    def clear_approaches(
        self, shoulders: np.ndarray, apples: np.ndarray, apple_radius_m: np.ndarray
    ) -> np.ndarray:
        """``(p,)`` bools: the arm's approach from ``shoulders[i]`` to ``apples[i]`` is
        clear (reach and the shoulder's own freedom are not checked here). Approaches
        the mesh screen leaves uncertain are decided by FCL."""
        s = np.ascontiguousarray(np.asarray(shoulders, dtype=np.float64).reshape(-1, 3))
        e = approach_ends(s, apples, apple_radius_m, self.stop_m)
        out = self._capsules_clear(s, e, np.full(len(s), self.arm_radius_m))
        if self.surface is not None:
            idx = np.flatnonzero(out)
            out[idx] = self._mesh_clear(s[idx], e[idx])
        return out

    def _mesh_clear(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Per arm sweep ``a[i] -> b[i]``: clear of the mesh (the screen, then FCL for
        what the screen leaves uncertain)."""
        state = self._mesh_state(a, b, self.arm_radius_m)
        for k in np.flatnonzero(state == -1):
            self.n_fcl += 1
            state[k] = self.scene.segment_free_radius(a[k], b[k], self.arm_radius_m)
        return state == 1

    def reach_matrix(
        self,
        shoulders: np.ndarray,
        apples: np.ndarray,
        apple_radius_m: np.ndarray,
        reach_m: float,
    ) -> np.ndarray:
        """``(m, n)`` bools: apple ``j`` is within ``reach_m`` of ``shoulders[i]`` and the
        arm's approach to it is clear (the same answers as :meth:`clear_approaches` on
        every pair within reach; the shoulder's own freedom is not checked here)."""
        s = np.ascontiguousarray(np.asarray(shoulders, dtype=np.float64).reshape(-1, 3))
        a = np.ascontiguousarray(np.asarray(apples, dtype=np.float64).reshape(-1, 3))
        r = np.ascontiguousarray(np.asarray(apple_radius_m, dtype=np.float64).reshape(-1))
        out = reach_matrix(
            s, a, r, reach_m * (1 + 1e-12), self.stop_m, self.arm_radius_m + MARGIN_M,
            self.p0, self.p1, self.r, self.lo, self.hi,
        )  # fmt: skip
        if self.surface is not None:
            rows, cols = np.nonzero(out)
            e = approach_ends(s[rows], a[cols], r[cols], self.stop_m)
            out[rows, cols] = self._mesh_clear(s[rows], e)
        return out
