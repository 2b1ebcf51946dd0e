"""The validator's own swept-sphere test against the obstacle mesh (python-fcl).

A capsule aligned with a segment is the exact volume a sphere sweeps along
it. A mesh BVH only reports surface contact, so waypoints are also tested for
lying inside the (closed) wood mesh with a winding-number ray test (a geometry
primitive shared with the collision layer, not a planner decision).
"""

from __future__ import annotations

import fcl
import numpy as np
import trimesh

from orchard.collision import MeshInside


def _rotation_z_to(direction: np.ndarray) -> np.ndarray:
    """Rotation matrix taking the +z axis onto the unit vector ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, direction)
    c = float(np.dot(z, direction))
    s = float(np.linalg.norm(v))
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx * ((1.0 - c) / (s * s))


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
            self._inside = MeshInside(
                np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
            )

    def segment_hits(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        """True when a sphere of ``radius_m`` swept from ``a`` to ``b`` touches the mesh."""
        if self._empty:
            return False
        d = b - a
        length = float(np.linalg.norm(d))
        if length < 1e-12:
            geom: fcl.CollisionGeometry = fcl.Sphere(radius_m)
            tf = fcl.Transform(a)
        else:
            geom = fcl.Capsule(radius_m, length)
            tf = fcl.Transform(_rotation_z_to(d / length), (a + b) / 2.0)
        request = fcl.CollisionRequest()
        result = fcl.CollisionResult()
        return fcl.collide(fcl.CollisionObject(geom, tf), self._wood, request, result) > 0

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Which points lie inside the wood mesh."""
        if self._empty or len(points) == 0:
            return np.zeros(len(points), dtype=bool)
        return np.array([self._inside.contains(p) for p in np.asarray(points, dtype=np.float64)])
