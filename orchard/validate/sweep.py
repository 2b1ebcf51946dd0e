"""Swept spheres and segment distances against one triangle mesh.

The mesh is one piece of the obstacle file (or the whole of it);
:mod:`orchard.validate.wood` asks every piece that can matter and combines the answers.

Answers come from exact segment-to-triangle distances over a grid of the triangles
(:mod:`orchard.collision.mesh_kernels`, compiled): a sphere of radius ``r`` swept along
a segment touches the mesh exactly when the segment's distance to some triangle is at
most ``r``. A distance at least :data:`DISTANCE_CAP_M` is not filed in the grid; when
it is asked for, python-fcl measures it (a capsule of radius 0 against the piece's
BVH, built then). :class:`FclSweeper` answers everything with python-fcl: the
reference the tests hold this class to.
"""

from __future__ import annotations

import math

import fcl
import numpy as np

from orchard.collision.mesh_kernels import (
    TriangleGrid,
    segment_distances,
    sweep_states,
    triangle_grid,
)
from orchard.validate.crossings import Crossings

DISTANCE_CAP_M = 0.3  # distances below this come from the grid, longer ones from FCL


def _quat_z_to(dx: float, dy: float, dz: float) -> list[float]:
    """Quaternion ``(w, x, y, z)`` turning +z onto the unit vector ``d`` (or onto ``-d``:
    capsules are symmetric, and this keeps the formula well conditioned)."""
    if dz < 0.0:
        dx, dy, dz = -dx, -dy, -dz
    w, x, y = 1.0 + dz, -dy, dx
    n = math.sqrt(w * w + x * x + y * y)
    return [w / n, x / n, y / n, 0.0]


class FclSweeper:
    """Sweeps spheres along segments against one triangle mesh ``(vertices, faces)``
    with python-fcl (one BVH of the mesh)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        self._vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        self._faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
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


class MeshSweeper:
    """Sweeps spheres along segments against one triangle mesh ``(vertices, faces)``:
    the compiled grid kernel, python-fcl for distances of ``grow_m`` or more (both built
    on first use). One grid, filed for ``grow_m`` (default :data:`DISTANCE_CAP_M`),
    serves the distances below it and every sweep up to that radius; a caller that
    needs distances only below a smaller cap passes a smaller ``grow_m``: the grid's
    cells then hold fewer triangles and every walk is cheaper."""

    def __init__(
        self, vertices: np.ndarray, faces: np.ndarray, grow_m: float = DISTANCE_CAP_M
    ) -> None:
        self._vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        self._faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        self._empty = len(self._faces) == 0
        self.grow_m = float(grow_m)
        self._grids: dict[float, TriangleGrid] = {}
        self._fcl: FclSweeper | None = None
        self._crossings: Crossings | None = None

    def _grid(self, grow_m: float) -> TriangleGrid:
        grid = self._grids.get(grow_m)
        if grid is None:
            grid = self._grids[grow_m] = triangle_grid(self._vertices[self._faces], grow_m)
        return grid

    def segment_hits(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        """True when a sphere of ``radius_m`` swept from ``a`` to ``b`` touches the mesh
        (its distance to the segment is at most ``radius_m``)."""
        return bool(self.hits_many(a, b, radius_m)[0])

    def hits_many(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> np.ndarray:
        """:meth:`segment_hits` of many segments ``a[i] -> b[i]`` of one radius."""
        if self._empty:
            return np.zeros(len(np.asarray(a).reshape(-1, 3)), dtype=bool)
        r = max(float(radius_m), 1e-9)
        return np.asarray(sweep_states(self._grid(max(r, self.grow_m)), a, b, r, 0.0) != 1)

    def distances_below_cap(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Per segment ``a[i] -> b[i]``: its distance to the mesh when below ``grow_m``,
        else ``inf`` (see :meth:`segment_distance`)."""
        if self._empty:
            return np.full(len(a), math.inf)
        # walked from ``b``: an arm approach ends there, near the apple's wood
        return segment_distances(self._grid(self.grow_m), b, a)

    def segment_distance(self, a: np.ndarray, b: np.ndarray, below: float = math.inf) -> float:
        """Distance from the segment ``a -> b`` to the mesh surface (0 when it crosses it;
        ``inf`` for an empty mesh), when it is below ``below``; else some value at least
        ``below``: a caller keeping the least distance over pieces passes the least so
        far, and python-fcl is asked only when that is beyond the grid's ``grow_m``."""
        if self._empty:
            return math.inf
        d = float(self.distances_below_cap(a, b)[0])
        if d < math.inf or below <= self.grow_m:
            return d
        if self._fcl is None:
            self._fcl = FclSweeper(self._vertices, self._faces)
        return self._fcl.segment_distance(a, b)

    def crossings(self, xyz: np.ndarray) -> tuple[int, int]:
        """``(signed, count)`` ray crossings above ``xyz`` (:mod:`orchard.validate.crossings`)."""
        if self._empty:
            return 0, 0
        if self._crossings is None:
            self._crossings = Crossings(self._vertices, self._faces)
        return self._crossings.crossings(xyz)
