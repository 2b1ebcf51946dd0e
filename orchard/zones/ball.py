"""Exact minimum enclosing ball of a 3D point set.

Algorithm: Gartner's pivoting variant of Welzl's method. The ball is always the
minimum ball of a support set S of at most four points. Each step takes the
point p farthest from the current centre (one vectorised scan); if p lies
outside, the new ball is the minimum ball of S + {p}, found exactly by
enumerating the support subsets that contain p (p must be on the new ball's
boundary, Welzl's lemma), and S becomes that subset. The radius grows strictly
at each step, so the loop ends, and at the end the ball is the minimum ball of
S and contains every point: it is the minimum enclosing ball. No randomness;
the result depends only on the points and their order.

Robustness: points within a relative tolerance of the sphere count as inside
(duplicates, cocircular and coplanar sets); numerically flat support sets
(collinear triples, coplanar quadruples) are skipped as candidates. The
returned radius is the largest distance from the returned centre to any input
point, so every point lies inside the ball in floating point.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from orchard.errors import InputError

_INSIDE_RTOL = 1e-10  # relative slack on r^2 when testing "inside"
_DEGENERATE = 1e-12  # squared sine-like ratio below which a support set is flat
_MAX_PIVOTS = 100_000  # safety valve; never reached in practice

Vec = tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class Ball:
    """A closed ball: ``center`` (3,) float64 and ``radius_m``."""

    center: np.ndarray
    radius_m: float

    def contains(self, points: np.ndarray, atol_m: float = 1e-9) -> np.ndarray:
        """Boolean mask of the points (n, 3) within ``radius_m + atol_m`` of the centre."""
        d = np.linalg.norm(np.asarray(points, dtype=np.float64) - self.center, axis=1)
        return np.asarray(d <= self.radius_m + atol_m)


def _sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


_HULL_TOL = -1e-9  # barycentric slack for "centre inside the support's hull"


def _sphere(support: list[Vec]) -> tuple[Vec, float, bool] | None:
    """Smallest sphere with all 1..4 points on its surface; None if numerically flat.

    Also says whether the centre lies in the convex hull of the points (then the
    sphere is the points' own minimum enclosing ball).
    """
    p0 = support[0]
    m = len(support)
    if m == 1:
        return p0, 0.0, True
    a = _sub(support[1], p0)
    aa = _dot(a, a)
    if aa <= 0.0:
        return None
    if m == 2:
        off: Vec = (0.5 * a[0], 0.5 * a[1], 0.5 * a[2])
        inside = True
    elif m == 3:
        b = _sub(support[2], p0)
        bb, ab = _dot(b, b), _dot(a, b)
        axb = _cross(a, b)
        den = 2.0 * _dot(axb, axb)
        if den <= 2.0 * _DEGENERATE * aa * bb:
            return None
        la, lb = bb * (aa - ab) / den, aa * (bb - ab) / den
        off = (la * a[0] + lb * b[0], la * a[1] + lb * b[1], la * a[2] + lb * b[2])
        inside = min(la, lb, 1.0 - la - lb) >= _HULL_TOL
    else:
        b = _sub(support[2], p0)
        c = _sub(support[3], p0)
        bb, cc = _dot(b, b), _dot(c, c)
        bxc, cxa, axb = _cross(b, c), _cross(c, a), _cross(a, b)
        det = _dot(a, bxc)
        if det * det <= _DEGENERATE * aa * bb * cc:
            return None
        k = 0.5 / det
        off = (
            k * (aa * bxc[0] + bb * cxa[0] + cc * axb[0]),
            k * (aa * bxc[1] + bb * cxa[1] + cc * axb[1]),
            k * (aa * bxc[2] + bb * cxa[2] + cc * axb[2]),
        )
        la, lb, lc = _dot(off, bxc) / det, _dot(off, cxa) / det, _dot(off, axb) / det
        inside = min(la, lb, lc, 1.0 - la - lb - lc) >= _HULL_TOL
    center = (p0[0] + off[0], p0[1] + off[1], p0[2] + off[2])
    return center, _dot(off, off), inside


def _ball_with(support: list[Vec], p: Vec) -> tuple[list[Vec], Vec, float]:
    """Minimum ball of ``support + [p]`` given that p lies outside the ball of ``support``.

    Candidates are the spheres through p and a subset of ``support`` whose centre
    lies in the subset's hull; the smallest one that contains every point wins.
    """
    pts = [*support, p]
    best: tuple[list[Vec], Vec, float] | None = None
    fallback: tuple[list[Vec], Vec, float] | None = None
    for size in range(0, len(support) + 1):
        for idx in combinations(range(len(support)), size):
            sub = [support[i] for i in idx] + [p]
            found = _sphere(sub)
            if found is None:
                continue
            c, r2, inside = found
            if best is not None and r2 >= best[2]:
                continue
            lim = r2 * (1.0 + _INSIDE_RTOL)
            if all(_dot(d, d) <= lim for d in (_sub(q, c) for q in pts)):
                if inside:
                    best = (sub, c, r2)
                elif fallback is None or r2 < fallback[2]:
                    fallback = (sub, c, r2)
    if best is not None:
        return best
    if fallback is not None:  # pragma: no cover - only under severe round-off
        return fallback
    far = max(support, key=lambda q: _dot(_sub(q, p), _sub(q, p)))  # pragma: no cover
    found = _sphere([far, p])  # pragma: no cover
    if found is None:  # pragma: no cover
        return [p], p, 0.0
    return [far, p], found[0], found[1]  # pragma: no cover


def _pivot(pts: np.ndarray) -> np.ndarray:
    first = tuple(float(x) for x in pts[0])
    support: list[Vec] = [first]  # type: ignore[list-item]
    center = np.array(first)
    r2 = 0.0
    for _ in range(_MAX_PIVOTS):
        d2 = np.einsum("ij,ij->i", pts - center, pts - center)
        far = int(np.argmax(d2))
        if d2[far] <= r2 * (1.0 + _INSIDE_RTOL):
            break
        p: Vec = tuple(float(x) for x in pts[far])  # type: ignore[assignment]
        support, c, r2_new = _ball_with(support, p)
        if r2_new <= r2:  # no progress in floating point: stop, radius fixed below
            break
        center, r2 = np.array(c), r2_new
    return center


def min_enclosing_ball(points: np.ndarray) -> Ball:
    """Exact minimum enclosing ball of ``points`` (n, 3), n >= 1.

    Deterministic (fixed internal order); duplicates, collinear and coplanar
    points are fine. Raises InputError for an empty, non-finite or mis-shaped array.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3), got {pts.shape}")
    if len(pts) == 0:
        raise InputError("points must hold at least one point, got 0")
    if not np.all(np.isfinite(pts)):
        raise InputError("points must be finite, got a NaN or infinite coordinate")
    origin = pts[0].copy()  # work near the origin for better conditioning
    local = np.ascontiguousarray(pts - origin)
    center_local = _pivot(local)
    radius = float(np.sqrt(np.max(np.sum((local - center_local) ** 2, axis=1))))
    center = np.array(center_local + origin, dtype=np.float64)
    center.setflags(write=False)
    return Ball(center=center, radius_m=radius)
