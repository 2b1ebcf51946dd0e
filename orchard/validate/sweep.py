"""The validator's own swept-sphere test against one triangle mesh (python-fcl).

A capsule aligned with a segment is the exact volume a sphere sweeps along it. The
mesh is one piece of the obstacle file (or the whole of it); :mod:`orchard.validate.wood`
asks every piece that can matter and combines the answers.
"""

from __future__ import annotations

import math

import fcl
import numpy as np

from orchard.validate.crossings import Crossings


def _quat_z_to(dx: float, dy: float, dz: float) -> list[float]:
    """Quaternion ``(w, x, y, z)`` turning +z onto the unit vector ``d`` (or onto ``-d``:
    capsules are symmetric, and this keeps the formula well conditioned)."""
    if dz < 0.0:
        dx, dy, dz = -dx, -dy, -dz
    w, x, y = 1.0 + dz, -dy, dx
    n = math.sqrt(w * w + x * x + y * y)
    return [w / n, x / n, y / n, 0.0]


class MeshSweeper:
    """Sweeps spheres along segments against one triangle mesh ``(vertices, faces)``."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        self._vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        self._faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        self._crossings: Crossings | None = None
        self._empty = len(self._faces) == 0
        if not self._empty:
            bvh = fcl.BVHModel()
            bvh.beginModel(len(self._vertices), len(self._faces))
            bvh.addSubModel(self._vertices, self._faces.astype(np.int32))
            bvh.endModel()
            self._wood = fcl.CollisionObject(bvh, fcl.Transform())
            # one query object, reshaped and moved per call (each new CollisionObject leaks)
            self._query_geom = fcl.Capsule(1e-9, 0.0)
            self._query = fcl.CollisionObject(self._query_geom, fcl.Transform())

    def _place(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> None:
        ax, ay, az = (float(v) for v in a)
        bx, by, bz = (float(v) for v in b)
        dx, dy, dz = bx - ax, by - ay, bz - az
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        geom = self._query_geom
        geom.radius = max(float(radius_m), 1e-9)
        geom.lz = length
        geom.computeLocalAABB()
        if length > 0.0:
            self._query.setQuatRotation(_quat_z_to(dx / length, dy / length, dz / length))
        else:
            self._query.setQuatRotation([1.0, 0.0, 0.0, 0.0])
        self._query.setTranslation(np.array([0.5 * (ax + bx), 0.5 * (ay + by), 0.5 * (az + bz)]))

    def segment_hits(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        """True when a sphere of ``radius_m`` swept from ``a`` to ``b`` touches the mesh."""
        if self._empty:
            return False
        self._place(a, b, radius_m)
        request = fcl.CollisionRequest()
        result = fcl.CollisionResult()
        return fcl.collide(self._query, self._wood, request, result) > 0

    def segment_distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """Distance from the segment ``a -> b`` to the mesh surface (0 when it crosses it;
        ``inf`` for an empty mesh). A sphere of radius ``r`` swept along the segment then
        clears the mesh surface by ``segment_distance - r``."""
        if self._empty:
            return math.inf
        self._place(a, b, 0.0)
        result = fcl.DistanceResult()
        d = float(fcl.distance(self._query, self._wood, fcl.DistanceRequest(), result))
        return max(d, 0.0)

    def crossings(self, xyz: np.ndarray) -> tuple[int, int]:
        """``(signed, count)`` ray crossings above ``xyz`` (:mod:`orchard.validate.crossings`)."""
        if self._empty:
            return 0, 0
        if self._crossings is None:
            self._crossings = Crossings(self._vertices, self._faces)
        return self._crossings.crossings(xyz)
