"""An FCL collision scene built from plain arrays: branch capsules and/or a wood mesh.

Capsules become solid ``fcl.Capsule`` primitives and the mesh one ``BVHModel``,
all in a ``DynamicAABBTreeCollisionManager``. A swept sphere along ``a -> b`` is
exactly a capsule of the sphere's radius whose axis is the segment, so
:meth:`FclScene.segment_free` is one collide of one query capsule. The query
capsule is a single ``CollisionObject`` whose length and radius are changed in
place (no new FCL objects per call: each new ``CollisionObject`` leaks ~32 bytes
in python-fcl 0.7). A mesh BVH only sees surfaces, so points and sweeps that
touch no surface are also tested for lying inside a closed mesh
(:class:`~orchard.collision.inside.MeshInside`).

FCL objects never leave the instance: build one ``FclScene`` per process from
the arrays (it does not pickle).
"""

from __future__ import annotations

import math

import fcl
import numpy as np

from orchard.collision.capsules import as_capsules, capsule_boxes, segment_segment_distance
from orchard.collision.inside import MeshInside
from orchard.errors import InputError

NEAR_M = 1e-3  # batched sweeps: a capsule this close to touching goes to FCL's narrow phase


def _placements(p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lengths ``(b,)``, quaternions ``(w, x, y, z)`` ``(b, 4)`` and centres ``(b, 3)`` of
    FCL's z-aligned capsules whose axes are ``p0 -> p1``.

    The quaternion turns +z onto the axis's unit vector ``d``, or onto ``-d`` where
    ``d`` points down (capsules are symmetric; that keeps the formula well
    conditioned). The sums of squares run left to right, as a dot product of one row
    does, so every capsule is placed exactly as when placed on its own. A zero-length
    axis gets length 0 and the identity rotation."""
    d = p1 - p0
    length = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    u = d / np.where(length > 0.0, length, 1.0)[:, None]
    u = np.where((u[:, 2] < 0.0)[:, None], -u, u)
    q = np.stack([1.0 + u[:, 2], -u[:, 1], u[:, 0], np.zeros(len(u))], axis=1)
    norm = np.sqrt(q[:, 0] * q[:, 0] + q[:, 1] * q[:, 1] + q[:, 2] * q[:, 2] + q[:, 3] * q[:, 3])
    q = q / norm[:, None]
    q[length <= 0.0] = (1.0, 0.0, 0.0, 0.0)
    return length, q, 0.5 * (p0 + p1)


def _stop_at_first(o1: fcl.CollisionObject, o2: fcl.CollisionObject, cdata: object) -> bool:
    """Broadphase callback that ends the query at the first contact.

    FCL ignores exceptions raised in a callback (it prints and carries on), so an
    interrupt arriving here is kept on ``cdata`` and raised again after the query."""
    if cdata.done:  # type: ignore[attr-defined]
        return True
    try:
        fcl.collide(o1, o2, cdata.request, cdata.result)  # type: ignore[attr-defined]
    except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
        cdata.error = exc  # type: ignore[attr-defined]
        cdata.done = True  # type: ignore[attr-defined]
        return True
    if cdata.result.is_collision:  # type: ignore[attr-defined]
        cdata.done = True  # type: ignore[attr-defined]
    return bool(cdata.done)  # type: ignore[attr-defined]


class FclScene:
    """Exact sphere and swept-sphere checks against wood (implements ``Checker``).

    ``capsule_*``: branches and trunk as solid capsules ``(b, 3), (b, 3), (b,)``.
    ``mesh_vertices``/``mesh_faces``: optional wood surface ``(v, 3)``, ``(f, 3)``.
    ``sphere_radius_m``: radius of the swept shoulder sphere (body plus clearance).
    ``mesh_inside_test``: also treat points inside the mesh as wood; ``None`` means
    "when the mesh is watertight" (an open mesh has no inside).
    """

    def __init__(
        self,
        capsule_p0: np.ndarray,
        capsule_p1: np.ndarray,
        capsule_radius_m: np.ndarray,
        mesh_vertices: np.ndarray | None = None,
        mesh_faces: np.ndarray | None = None,
        *,
        sphere_radius_m: float,
        mesh_inside_test: bool | None = None,
    ) -> None:
        if not (np.isfinite(sphere_radius_m) and sphere_radius_m >= 0.0):
            raise InputError(f"sphere_radius_m must be >= 0, got {sphere_radius_m}")
        self.sphere_radius_m = float(sphere_radius_m)
        p0, p1, r = as_capsules(capsule_p0, capsule_p1, capsule_radius_m)
        self.n_capsules = len(p0)
        self.n_point_checks = 0
        self.n_segment_checks = 0
        self._geoms: list[fcl.CollisionGeometry] = []
        objs: list[fcl.CollisionObject] = []
        self._cap_p0, self._cap_p1, self._cap_r = p0, p1, r
        self._cap_lo, self._cap_hi = capsule_boxes(p0, p1, r)
        lengths, quats, centres = _placements(p0, p1)
        for length, q, c, radius in zip(
            lengths.tolist(), quats, centres, np.where(r > 0.0, r, 1e-12).tolist(), strict=True
        ):
            geom = fcl.Capsule(radius, length)
            self._geoms.append(geom)
            objs.append(fcl.CollisionObject(geom, fcl.Transform(q, c)))
        self._inside: MeshInside | None = None
        self.n_faces = 0
        if (mesh_vertices is None) != (mesh_faces is None):
            raise InputError("mesh_vertices and mesh_faces must be given together")
        if mesh_vertices is not None and mesh_faces is not None:
            v = np.ascontiguousarray(np.asarray(mesh_vertices, dtype=np.float64).reshape(-1, 3))
            f = np.ascontiguousarray(np.asarray(mesh_faces, dtype=np.int64).reshape(-1, 3))
            if len(f):
                if not np.all(np.isfinite(v)):
                    raise InputError("mesh_vertices must be finite")
                if f.min() < 0 or f.max() >= len(v):
                    raise InputError(
                        f"mesh_faces must index 0..{len(v) - 1}, got {f.min()}..{f.max()}"
                    )
                bvh = fcl.BVHModel()
                bvh.beginModel(len(v), len(f))
                bvh.addSubModel(v, f.astype(np.int32))
                bvh.endModel()
                self._geoms.append(bvh)
                objs.append(fcl.CollisionObject(bvh, fcl.Transform()))
                self.n_faces = len(f)
                inside = MeshInside(v, f)
                use = inside.watertight if mesh_inside_test is None else mesh_inside_test
                self._inside = inside if use else None
        self._objects = objs
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        if objs:
            self._manager.registerObjects(objs)
        self._manager.setup()
        self._query_geom = fcl.Capsule(max(self.sphere_radius_m, 1e-12), 0.0)
        self._query = fcl.CollisionObject(self._query_geom, fcl.Transform())
        self._request = fcl.CollisionRequest()  # read-only; a fresh result per call

    @property
    def mesh_inside_test(self) -> bool:
        """Whether points inside the (closed) mesh count as wood."""
        return self._inside is not None

    @property
    def inside(self) -> MeshInside | None:
        """The closed mesh's inside test, or None (no mesh, or not closed)."""
        return self._inside

    def _place_query(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> None:
        """Shape and move the one query capsule onto ``a -> b`` (plain floats: fast)."""
        ax, ay, az = a.tolist()
        bx, by, bz = b.tolist()
        dx, dy, dz = bx - ax, by - ay, bz - az
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        geom = self._query_geom
        geom.radius = max(float(radius_m), 1e-12)
        geom.lz = length
        geom.computeLocalAABB()
        if length > 0.0:
            if dz < 0.0:  # the capsule is symmetric: aim +z along -d instead
                dx, dy, dz = -dx, -dy, -dz
            w, x, y = 1.0 + dz / length, -dy / length, dx / length
            n = math.sqrt(w * w + x * x + y * y)
            self._query.setQuatRotation([w / n, x / n, y / n, 0.0])
        else:
            self._query.setQuatRotation([1.0, 0.0, 0.0, 0.0])
        self._query.setTranslation(0.5 * (a + b))

    def _hits(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        if not self._objects:
            return False
        self._place_query(a, b, radius_m)
        cdata = fcl.CollisionData(request=self._request, result=fcl.CollisionResult())
        cdata.error = None
        self._manager.collide(self._query, cdata, _stop_at_first)
        if cdata.error is not None:
            raise cdata.error
        if cdata.result.is_collision:
            return True
        # no surface contact: the whole swept sphere is on one side of the mesh surface
        return self._inside is not None and self._inside.contains(a)

    @staticmethod
    def _point(x: np.ndarray) -> np.ndarray:
        p = np.asarray(x, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(p)):
            raise InputError(f"point must be finite, got {p.tolist()}")
        return p

    def point_free(self, xyz: np.ndarray) -> bool:
        """A sphere of ``sphere_radius_m`` at ``xyz`` touches no wood."""
        self.n_point_checks += 1
        p = self._point(xyz)
        return not self._hits(p, p, self.sphere_radius_m)

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """A sphere of ``sphere_radius_m`` swept along ``a -> b`` touches no wood."""
        return self.segment_free_radius(a, b, self.sphere_radius_m)

    def segment_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        """A sphere of ``radius_m`` swept along ``a -> b`` touches no wood (the arm check)."""
        if not (np.isfinite(radius_m) and radius_m >= 0.0):
            raise InputError(f"radius_m must be >= 0, got {radius_m}")
        self.n_segment_checks += 1
        return not self._hits(self._point(a), self._point(b), radius_m)

    def segments_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> np.ndarray:
        """``(n,)`` bools: :meth:`segment_free_radius` of each sweep ``a[i] -> b[i]``.

        For a scene of capsules only, FCL's narrow phase is asked about every capsule
        within ``NEAR_M`` of touching the sweep (found by box overlap, then the exact
        segment distance of :func:`~orchard.collision.capsules.segment_segment_distance`);
        the others are further from it than FCL's own tolerance, so its broadphase would
        hand them to the narrow phase only to hear "apart". A scene with a mesh asks the
        whole scene, sweep by sweep."""
        if not (np.isfinite(radius_m) and radius_m >= 0.0):
            raise InputError(f"radius_m must be >= 0, got {radius_m}")
        a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        if len(a) != len(b):
            raise InputError(f"sweep ends differ in number: {len(a)} starts, {len(b)} ends")
        bad = ~(np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1))
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(f"sweep ends must be finite, got {a[i].tolist()} -> {b[i].tolist()}")
        self.n_segment_checks += len(a)
        free = np.ones(len(a), dtype=bool)
        if self.n_faces:
            for i in range(len(a)):
                free[i] = not self._hits(a[i], b[i], radius_m)
            return free
        if not self._objects or len(a) == 0:
            return free
        pad = float(radius_m) + NEAR_M
        lo, hi = np.minimum(a, b) - pad, np.maximum(a, b) + pad
        meets = lo[:, 0, None] <= self._cap_hi[None, :, 0]
        for ax in range(3):
            if ax:
                meets &= lo[:, ax, None] <= self._cap_hi[None, :, ax]
            meets &= hi[:, ax, None] >= self._cap_lo[None, :, ax]
        rows, caps = np.nonzero(meets)
        gap = segment_segment_distance(a[rows], b[rows], self._cap_p0[caps], self._cap_p1[caps])
        near = gap <= self._cap_r[caps] + pad
        rows, caps = rows[near], caps[near]
        if len(rows) == 0:
            return free
        starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
        for lo_k, hi_k in zip(starts.tolist(), np.r_[starts[1:], len(rows)].tolist(), strict=True):
            i = int(rows[lo_k])
            self._place_query(a[i], b[i], radius_m)
            for k in caps[lo_k:hi_k].tolist():
                result = fcl.CollisionResult()
                fcl.collide(self._query, self._objects[k], self._request, result)
                if result.is_collision:
                    free[i] = False
                    break
        return free
