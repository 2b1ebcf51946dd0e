"""A fast :class:`~orchard.collision.interfaces.Checker` for capsule wood (compiled).

The same questions as :class:`~orchard.collision.scene.FclScene` (a sphere at a point,
a sphere swept along a segment, touching no capsule), answered by the numba kernel
of :mod:`orchard.collision.kernels` with a safety margin (``margin_m``) so that it
never calls free what FCL calls touching. It serves the thousands of validity checks
inside an OMPL query; the moves a plan keeps are confirmed with FCL
(:class:`~orchard.collision.moves.MovePlanner` ``confirm=``). Capsules only: a tree
with mesh wood keeps FCL for everything.
"""

from __future__ import annotations

import numpy as np

from orchard.collision.capsules import CapsuleChecker
from orchard.collision.kernels import capsule_boxes, segment_clear, segments_clear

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
