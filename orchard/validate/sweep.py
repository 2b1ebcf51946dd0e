"""The validator's own swept-sphere test against the obstacle mesh (python-fcl).

A capsule aligned with a segment is the exact volume a sphere sweeps along
it. A mesh BVH only reports surface contact, so waypoints are also tested for
lying inside the (closed) wood mesh with a winding-number ray test (a geometry
primitive shared with the collision layer, not a planner decision).
"""

from __future__ import annotations

import math

import fcl
import numpy as np
import trimesh

from orchard.collision import MeshInside


def _quat_z_to(d: np.ndarray) -> list[float]:
    """Quaternion ``(w, x, y, z)`` turning +z onto the unit vector ``d`` (or onto ``-d``:
    capsules are symmetric, and this keeps the formula well conditioned)."""
    if d[2] < 0.0:
        d = -d
    q = np.array([1.0 + d[2], -d[1], d[0], 0.0])
    return (q / np.linalg.norm(q)).tolist()


class MeshSweeper:
    """Sweeps spheres along segments against one triangle mesh."""

    def __init__(self, mesh: trimesh.Trimesh) -> None:
        self._mesh = mesh
        self._empty = len(mesh.faces) == 0
        if not self._empty:
            bvh = fcl.BVHModel()
            bvh.beginModel(len(mesh.vertices), len(mesh.faces))
            bvh.addSubModel(
                np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int32)
            )
            bvh.endModel()
            self._wood = fcl.CollisionObject(bvh, fcl.Transform())
            # one query object, reshaped and moved per call (each new CollisionObject leaks)
            self._query_geom = fcl.Capsule(1e-9, 0.0)
            self._query = fcl.CollisionObject(self._query_geom, fcl.Transform())
            self._inside = MeshInside(
                np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
            )

    def _place(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> None:
        d = b - a
        length = float(np.linalg.norm(d))
        geom = self._query_geom
        geom.radius = max(float(radius_m), 1e-9)
        geom.lz = length
        geom.computeLocalAABB()
        if length > 0.0:
            self._query.setQuatRotation(_quat_z_to(d / length))
        else:
            self._query.setQuatRotation([1.0, 0.0, 0.0, 0.0])
        self._query.setTranslation(0.5 * (a + b))

    def segment_hits(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        """True when a sphere of ``radius_m`` swept from ``a`` to ``b`` touches the mesh."""
        if self._empty:
            return False
        self._place(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64), radius_m)
        request = fcl.CollisionRequest()
        result = fcl.CollisionResult()
        return fcl.collide(self._query, self._wood, request, result) > 0

    def segment_distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """Distance from the segment ``a -> b`` to the mesh surface (0 when it crosses it;
        ``inf`` for an empty mesh). A sphere of radius ``r`` swept along the segment then
        clears the mesh surface by ``segment_distance - r``."""
        if self._empty:
            return math.inf
        self._place(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64), 0.0)
        result = fcl.DistanceResult()
        d = float(fcl.distance(self._query, self._wood, fcl.DistanceRequest(), result))
        return max(d, 0.0)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Which points lie inside the wood mesh."""
        if self._empty or len(points) == 0:
            return np.zeros(len(points), dtype=bool)
        return np.array([self._inside.contains(p) for p in np.asarray(points, dtype=np.float64)])
