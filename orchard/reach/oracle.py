"""The reach oracle: which shoulder positions are free, and which arm approaches are clear,
for many candidate positions at once.

Wood comes as capsules (procedural trees, and the branches of any tree given as
capsules) and/or a triangle mesh (loaded trees).

* Capsules are answered exactly by compiled segment-to-segment distances
  (:mod:`orchard.collision.kernels`), with a safety margin of :data:`MARGIN_M` so that
  the oracle never calls clear what FCL calls touching.
* A mesh is answered by compiled segment-to-triangle distances over a grid of the
  triangles (:mod:`orchard.collision.mesh_kernels`): a sweep farther than its radius
  plus the margin from every triangle is clear, one nearer than its radius minus the
  margin is blocked, and the few in between are decided by FCL one by one. A shoulder
  sphere wholly inside closed wood touches no triangle, so free positions are also
  tested for lying inside (:class:`~orchard.collision.MeshInside`).

``True`` always means certainly free or clear; the plan then confirms every position
and approach it uses with FCL (:mod:`orchard.reach.confirm`).
"""

from __future__ import annotations

import numpy as np

from orchard.collision import FclScene, MeshInside
from orchard.collision.capsules import capsule_boxes
from orchard.collision.kernels import reach_matrix, segments_clear
from orchard.collision.mesh_kernels import TriangleGrids
from orchard.collision.reach import approach_ends

MARGIN_M = 1e-5  # the oracle's capsule answers keep this much more gap than FCL needs
CHUNK = 2048  # segments checked together against the capsules near them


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
        grids: TriangleGrids | None = None,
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
        self.surface: TriangleGrids | None = None
        if has_mesh:
            self.surface = (
                TriangleGrids.of_mesh(mesh_vertices, mesh_faces, MARGIN_M)  # type: ignore[arg-type]
                if grids is None
                else grids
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
        """Per sweep: 1 clear, 0 blocked, -1 uncertain (within the margin of touching)."""
        assert self.surface is not None
        return self.surface.states(a, b, radius_m)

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
