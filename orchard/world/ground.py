"""The ground: its height under any point, flat or following sloped terrain.

A robot's platform stands on the ground, so its lift range (``lift_min_m`` ..
``lift_max_m``) and its carry height are heights *above the ground under the
shoulder*, not above ``z = 0``. On flat ground (the default, no points) that is
``z = 0`` everywhere, as in every procedural world. Orchards on a slope are not flat:
a 24 m row rising 10 % puts its east end 2.4 m above its west end, and with a flat
ground the lift would not reach that end's upper apples.

A :class:`Ground` with points is the surface through them: linear on their Delaunay
triangles seen from above (a TIN, as a surveyed terrain model is), along the line
when the points lie on one line (a single row), and outside them the height of the
nearest point of their outline. The points come from a file of surveyed ground points
(``ground_csv``) or from the wood (:func:`ground_from_wood`): each tree's base (the foot
of its trunk, its lowest wood) and, along a tree longer than ``LONG_TREE_M`` (a hedge
given whole), the lowest wood of each metre (its posts' feet), without the metres
whose lowest wood stands clearly above its neighbours' (a wire between posts).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import Delaunay, QhullError

SOURCES = ("flat", "wood", "file")
LINE_WIDTH_M = 0.1  # points within this of one line are a line (a single row)
MERGE_M = 1e-6  # points closer than this seen from above are one point (heights averaged)


def _empty() -> np.ndarray:
    return np.zeros((0, 3), dtype=np.float64)


@dataclass(frozen=True, eq=False)
class Ground:
    """The ground's height: ``z = 0`` when ``points_xyz`` is empty, else the surface
    through the points (see the module docstring). ``source`` says where they came
    from: ``"flat"``, ``"wood"`` or ``"file"``."""

    points_xyz: np.ndarray = field(default_factory=_empty)
    source: str = "flat"

    def __post_init__(self) -> None:
        pts = np.asarray(self.points_xyz, dtype=np.float64).reshape(-1, 3)
        if not np.all(np.isfinite(pts)):
            raise ValueError("ground points must be finite")
        if self.source not in SOURCES:
            raise ValueError(f"ground source {self.source!r} (have: {', '.join(SOURCES)})")
        pts = _merged(pts)
        pts.setflags(write=False)
        object.__setattr__(self, "points_xyz", pts)
        object.__setattr__(self, "_surface", _Surface(pts))

    def __reduce__(self) -> tuple[type[Ground], tuple[np.ndarray, str]]:
        return (Ground, (np.array(self.points_xyz), self.source))

    @property
    def is_flat(self) -> bool:
        """True when the ground is ``z = 0`` everywhere."""
        return len(self.points_xyz) == 0

    def heights_m(self, xy: np.ndarray) -> np.ndarray:
        """The ground's z under each point ``(..., 2)`` or ``(..., 3)`` (only x, y read)."""
        q = np.asarray(xy, dtype=np.float64)
        flat = q.reshape(-1, q.shape[-1])[:, :2]
        out = self._surface.at(flat)  # type: ignore[attr-defined]
        return out.reshape(q.shape[:-1])

    def height_m(self, xy: np.ndarray) -> float:
        return float(self.heights_m(np.asarray(xy, dtype=np.float64).reshape(1, -1))[0])

    def span_m(
        self, lo_xy: np.ndarray, hi_xy: np.ndarray, step_m: float = 0.25
    ) -> tuple[float, float]:
        """The lowest and highest ground over the box ``lo_xy..hi_xy`` seen from above
        (sampled every ``step_m`` on its outline and inside, and at every point inside)."""
        lo, hi = np.asarray(lo_xy, dtype=np.float64)[:2], np.asarray(hi_xy, dtype=np.float64)[:2]
        if self.is_flat:
            return 0.0, 0.0
        axes = [np.unique(np.r_[np.arange(lo[d], hi[d], step_m), hi[d]]) for d in range(2)]
        gx, gy = np.meshgrid(*axes, indexing="ij")
        q = np.column_stack([gx.ravel(), gy.ravel()])
        inside = np.all((self.points_xyz[:, :2] >= lo) & (self.points_xyz[:, :2] <= hi), axis=1)
        z = np.r_[self.heights_m(q), self.points_xyz[inside, 2]]
        return float(z.min()), float(z.max())

    def max_slope(self) -> float:
        """The steepest slope of the ground (metres of height per metre across): no two
        points' heights differ by more than this times their distance seen from above."""
        return float(self._surface.max_slope())  # type: ignore[attr-defined]

    def mapped(self, f: Callable[[np.ndarray], np.ndarray]) -> Ground:
        """The ground with its points moved by ``f`` (a turn about z: heights kept)."""
        if self.is_flat:
            return self
        return Ground(f(self.points_xyz), self.source)


def _merged(pts: np.ndarray) -> np.ndarray:
    """Points sorted by x, y, with points closer than ``MERGE_M`` from above merged."""
    if len(pts) == 0:
        return _empty()
    key = np.round(pts[:, :2] / MERGE_M).astype(np.int64)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    out = np.zeros((len(uniq), 3))
    count = np.bincount(inverse, minlength=len(uniq)).astype(np.float64)
    for d in range(3):
        out[:, d] = np.bincount(inverse, weights=pts[:, d], minlength=len(uniq)) / count
    return out


class _Surface:
    """The interpolation behind :class:`Ground` (not part of its fields)."""

    def __init__(self, pts: np.ndarray) -> None:
        self.pts = pts
        self.kind = "flat" if len(pts) == 0 else "point" if len(pts) == 1 else "line"
        if len(pts) < 2:
            return
        centre = pts[:, :2].mean(axis=0)
        _, _, vt = np.linalg.svd(pts[:, :2] - centre, full_matrices=False)
        self.centre, self.axis = centre, vt[0]
        across = np.abs((pts[:, :2] - centre) @ vt[1]) if len(vt) > 1 else np.zeros(len(pts))
        along = (pts[:, :2] - centre) @ vt[0]
        order = np.argsort(along, kind="stable")
        self.t, self.tz = along[order], pts[order, 2]
        if len(pts) >= 3 and float(across.max()) > LINE_WIDTH_M:
            try:
                self.tri = Delaunay(pts[:, :2])
            except QhullError:  # all on one line after all
                return
            self.kind = "tin"
            edges = np.asarray(self.tri.convex_hull, dtype=np.int64)
            self.e0, self.e1 = pts[edges[:, 0]], pts[edges[:, 1]]

    def at(self, q: np.ndarray) -> np.ndarray:
        if self.kind == "flat":
            return np.zeros(len(q))
        if self.kind == "point":
            return np.full(len(q), float(self.pts[0, 2]))
        if self.kind == "line":
            return np.interp((q - self.centre) @ self.axis, self.t, self.tz)
        simplex = self.tri.find_simplex(q)
        out = np.empty(len(q))
        inside = simplex >= 0
        if inside.any():
            s = simplex[inside]
            t = self.tri.transform[s]
            b = np.einsum("nij,nj->ni", t[:, :2], q[inside] - t[:, 2])
            bary = np.column_stack([b, 1.0 - b.sum(axis=1)])
            out[inside] = np.einsum("ni,ni->n", bary, self.pts[self.tri.simplices[s], 2])
        if (~inside).any():
            out[~inside] = self._outline(q[~inside])
        return out

    def max_slope(self) -> float:
        """The largest gradient of the surface: of its triangles (a TIN; outside it the
        height is the nearest outline point's, which changes no faster), of the line's
        pieces, or 0."""
        if self.kind in ("flat", "point"):
            return 0.0
        if self.kind == "line":
            dt, dz = np.diff(self.t), np.diff(self.tz)
            steep = np.abs(dz[dt > 0]) / dt[dt > 0]
            return float(steep.max()) if len(steep) else 0.0
        p = self.pts[self.tri.simplices]  # (k, 3, 3)
        e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        n = np.cross(e1, e2)
        seen = np.abs(n[:, 2]) > 1e-12  # triangles that are not slivers seen from above
        if not seen.any():
            return 0.0
        return float((np.hypot(n[seen, 0], n[seen, 1]) / np.abs(n[seen, 2])).max())

    def _outline(self, q: np.ndarray) -> np.ndarray:
        """Heights at the nearest point of the outline (the hull's edges)."""
        a, b = self.e0[:, :2], self.e1[:, :2]
        ab = b - a
        length2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
        t = np.clip(((q[:, None, :] - a[None]) * ab[None]).sum(axis=2) / length2, 0.0, 1.0)
        foot = a[None] + t[..., None] * ab[None]
        d2 = ((q[:, None, :] - foot) ** 2).sum(axis=2)
        k = np.argmin(d2, axis=1)
        rows = np.arange(len(q))
        tk = t[rows, k]
        return (1.0 - tk) * self.e0[k, 2] + tk * self.e1[k, 2]


FLAT = Ground()  # z = 0 everywhere
