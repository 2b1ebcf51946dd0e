"""Fast :class:`~orchard.collision.interfaces.Checker` s for the wood (compiled).

The same questions as :class:`~orchard.collision.scene.FclScene` (a sphere at a point,
a sphere swept along a segment, touching no wood), answered by the numba kernels of
:mod:`orchard.collision.kernels` (capsules) and :mod:`orchard.collision.mesh_kernels`
(a triangle mesh) with a safety margin (``margin_m``) so that they never call free
what FCL calls touching. They serve the thousands of validity checks inside an OMPL
query; the moves a plan keeps are confirmed with FCL
(:class:`~orchard.collision.moves.MovePlanner` ``confirm=``).
"""

from __future__ import annotations

import numpy as np

from orchard.collision.capsules import CapsuleChecker, capsule_boxes
from orchard.collision.kernels import segment_clear, segments_clear
from orchard.collision.mesh_kernels import TriangleGrids
from orchard.collision.scene import FclScene

DEFAULT_MARGIN_M = 1e-5


class KernelChecker(CapsuleChecker):
    """:class:`CapsuleChecker`'s questions answered by the compiled kernel, with a margin;
    ``clearance`` and the call counters are the reference checker's."""

    def __init__(
        self,
        capsule_p0: np.ndarray,
        capsule_p1: np.ndarray,
        capsule_radius_m: np.ndarray,
        *,
        sphere_radius_m: float,
        margin_m: float = DEFAULT_MARGIN_M,
    ) -> None:
        super().__init__(capsule_p0, capsule_p1, capsule_radius_m, sphere_radius_m)
        self.p0, self.p1, self.radius_m = (
            np.ascontiguousarray(a) for a in (self.p0, self.p1, self.radius_m)
        )
        self.lo, self.hi = capsule_boxes(self.p0, self.p1, self.radius_m)
        self.margin_m = float(margin_m)

    def _free(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        return bool(
            segment_clear(
                float(a[0]), float(a[1]), float(a[2]), float(b[0]), float(b[1]), float(b[2]),
                radius_m + self.margin_m, self.p0, self.p1, self.radius_m, self.lo, self.hi,
            )
        )  # fmt: skip

    def point_free(self, xyz: np.ndarray) -> bool:
        self.n_point_checks += 1
        return self._free(xyz, xyz, self.sphere_radius_m)

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        self.n_segment_checks += 1
        return self._free(a, b, self.sphere_radius_m)

    # The OMPL callbacks' inner loop (orchard.collision.detour): the same questions with
    # the coordinates as floats, so that no array is built per check.
    def point_free_xyz(self, x: float, y: float, z: float) -> bool:
        """:meth:`point_free` of the point ``(x, y, z)``."""
        self.n_point_checks += 1
        return self._free_xyz(x, y, z, x, y, z)

    def segment_free_xyz(
        self, ax: float, ay: float, az: float, bx: float, by: float, bz: float
    ) -> bool:
        """:meth:`segment_free` of the segment ``(ax, ay, az) -> (bx, by, bz)``."""
        self.n_segment_checks += 1
        return self._free_xyz(ax, ay, az, bx, by, bz)

    def _free_xyz(self, ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> bool:
        """:meth:`_free` of the checker's sphere, coordinates as floats."""
        return bool(
            segment_clear(
                ax, ay, az, bx, by, bz, self.sphere_radius_m + self.margin_m,
                self.p0, self.p1, self.radius_m, self.lo, self.hi,
            )
        )  # fmt: skip

    def segment_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        self.n_segment_checks += 1
        return self._free(a, b, float(radius_m))

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, 3))
        b = np.ascontiguousarray(np.asarray(b, dtype=np.float64).reshape(-1, 3))
        self.n_segment_checks += len(a)
        r = np.full(len(a), self.sphere_radius_m + self.margin_m)
        return np.asarray(
            segments_clear(a, b, r, self.p0, self.p1, self.radius_m, self.lo, self.hi)
        )


class MeshKernelChecker(KernelChecker):
    """:class:`KernelChecker` for capsules and a triangle mesh: a sweep clear of the
    capsules is then measured against the mesh's triangles (exact distances); one
    within the margin of touching goes to ``scene`` (FCL, the same wood). A sphere
    wholly inside closed wood touches no triangle, so a sweep clear of every triangle
    counts as free only if its start is not inside (``scene``'s inside test: a sweep
    that crosses no surface lies all on one side of it). ``grids``: the mesh's triangle
    grids if already built (shared with the tree's reach oracle); their margin is the
    mesh's."""

    def __init__(
        self,
        capsule_p0: np.ndarray,
        capsule_p1: np.ndarray,
        capsule_radius_m: np.ndarray,
        mesh_vertices: np.ndarray,
        mesh_faces: np.ndarray,
        scene: FclScene,
        *,
        sphere_radius_m: float,
        margin_m: float = DEFAULT_MARGIN_M,
        grids: TriangleGrids | None = None,
    ) -> None:
        super().__init__(
            capsule_p0, capsule_p1, capsule_radius_m,
            sphere_radius_m=sphere_radius_m, margin_m=margin_m,
        )  # fmt: skip
        self.grids = (
            TriangleGrids.of_mesh(mesh_vertices, mesh_faces, margin_m) if grids is None else grids
        )
        self.scene = scene

    def _free_xyz(self, ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> bool:
        """The mesh is asked with arrays: :meth:`_free` of the checker's sphere."""
        return self._free(np.array([ax, ay, az]), np.array([bx, by, bz]), self.sphere_radius_m)

    def _free(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        if not super()._free(a, b, radius_m):
            return False
        state = int(self.grids.states(a, b, radius_m)[0])
        if state == -1:
            return self.scene.segment_free_radius(a, b, radius_m)
        if state == 0:
            return False
        inside = self.scene.inside
        return inside is None or not inside.contains(a)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        self.n_segment_checks += len(a)
        return np.array([self._free(p, q, self.sphere_radius_m) for p, q in zip(a, b, strict=True)])
