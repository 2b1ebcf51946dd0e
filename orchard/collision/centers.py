"""Move a zone centre (the shoulder position) out of wood, keeping its apples in reach."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from orchard.collision.interfaces import StateChecker
from orchard.errors import InputError

REACH_TOL_M = 1e-9
_GOLDEN = np.pi * (3.0 - np.sqrt(5.0))


@dataclass(frozen=True, eq=False)
class CenterFix:
    """Where the zone's shoulder stands: ``center`` (3,), whether it ``moved``, whether a
    free position within reach of all apples was ``feasible``, and the ``shift_m``."""

    center: np.ndarray
    moved: bool
    feasible: bool
    shift_m: float


def fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` nearly uniform unit vectors (deterministic)."""
    i = np.arange(n, dtype=np.float64) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = _GOLDEN * i
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def relocate_center(
    center: np.ndarray,
    apple_xyz: np.ndarray,
    beta_m: float,
    checker: StateChecker,
    *,
    z_range_m: tuple[float, float] | None = None,
    seed: int = 0,
    shells: int = 24,
    directions: int = 128,
    box_samples: int = 2000,
    max_checks: int = 6000,
    refine: int = 12,
    refine_steps: int = 8,
) -> CenterFix:
    """The nearest free shoulder position with every apple within ``beta_m / 2``.

    A centre that is free, in ``z_range_m`` and within reach of its apples stays.
    Otherwise the search walks out over ``shells`` spherical shells around it
    (``directions`` Fibonacci directions each, rotated per ``seed``), keeping only
    points inside the feasible region (the intersection of the balls
    ``B(apple_i, beta_m / 2)`` and the z slab). On the first shell with free
    points, up to ``refine`` of them are pulled back towards the centre by
    bisection and the nearest wins. If no shell has one (a region too small for
    the shells), ``box_samples`` seeded points in the region's bounding box are
    tried nearest first. At most ``max_checks`` ``point_free`` calls are spent
    before bisection. ``feasible=False`` (centre unchanged) means: split the zone.
    """
    c = np.asarray(center, dtype=np.float64).reshape(3)
    apples = np.asarray(apple_xyz, dtype=np.float64).reshape(-1, 3)
    if not (np.isfinite(beta_m) and beta_m > 0.0):
        raise InputError(f"beta_m must be > 0, got {beta_m}")
    if not np.all(np.isfinite(c)):
        raise InputError(f"zone centre must be finite, got {c.tolist()}")
    zlo, zhi = (
        (-np.inf, np.inf) if z_range_m is None else (float(z_range_m[0]), float(z_range_m[1]))
    )
    if not zlo <= zhi:
        raise InputError(f"z_range_m needs lo <= hi, got {z_range_m}")
    half = 0.5 * float(beta_m)

    def ok(p: np.ndarray) -> np.ndarray:
        p = p.reshape(-1, 3)
        good = (p[:, 2] >= zlo) & (p[:, 2] <= zhi)
        if len(apples):
            d2 = np.sum((p[:, None, :] - apples[None]) ** 2, axis=2)
            good &= np.all(d2 <= (half + REACH_TOL_M) ** 2, axis=1)
        return good

    if ok(c)[0] and checker.point_free(c):
        return CenterFix(c, False, True, 0.0)
    rng = np.random.default_rng(seed)
    if len(apples):
        box_lo = np.max(apples, axis=0) - half
        box_hi = np.min(apples, axis=0) + half
        r_max = float(np.min(np.linalg.norm(apples - c, axis=1))) + half
    else:
        box_lo, box_hi = c - 2.0 * half, c + 2.0 * half
        r_max = 2.0 * half
    box_lo[2], box_hi[2] = max(box_lo[2], zlo), min(box_hi[2], zhi)
    if np.any(box_hi < box_lo):
        return CenterFix(c, False, False, 0.0)
    unit = fibonacci_sphere(directions) @ _random_rotation(rng).T
    checks = 0
    for k in range(1, shells + 1):
        cand = c + (k * r_max / shells) * unit
        cand = cand[ok(cand)]
        cand = cand[: max(0, max_checks - checks)]
        checks += len(cand)
        free = [p for p in cand if checker.point_free(p)]
        if free:
            picks = np.linspace(0, len(free) - 1, min(refine, len(free))).round().astype(int)
            pulled = [_pull_back(c, free[i], ok, checker, refine_steps) for i in np.unique(picks)]
            dist = [float(np.linalg.norm(p - c)) for p in pulled]
            best = pulled[int(np.argmin(dist))]
            return CenterFix(best, True, True, min(dist))
        if checks >= max_checks:
            return CenterFix(c, False, False, 0.0)
    cand = rng.uniform(box_lo, box_hi, size=(box_samples, 3))
    cand = cand[ok(cand)]
    order = np.argsort(np.linalg.norm(cand - c, axis=1), kind="stable")
    for p in cand[order[: max(0, max_checks - checks)]]:
        if checker.point_free(p):
            best = _pull_back(c, p, ok, checker, refine_steps)
            return CenterFix(best, True, True, float(np.linalg.norm(best - c)))
    return CenterFix(c, False, False, 0.0)


def _pull_back(
    c: np.ndarray,
    p: np.ndarray,
    ok: Callable[[np.ndarray], np.ndarray],
    checker: StateChecker,
    steps: int,
) -> np.ndarray:
    """Bisect on the segment ``c -> p`` for a nearer point that is still free and feasible."""
    good, bad = p, c
    for _ in range(steps):
        mid = 0.5 * (good + bad)
        if ok(mid)[0] and checker.point_free(mid):
            good = mid
        else:
            bad = mid
    return good
