"""Hanging apples on fruiting wood without touching wood or each other.

Candidates hang just below or beside a fruiting segment, their surface a
short stem (2-20 mm) away from the branch surface. A candidate is kept only
if it clears every capsule and the tree's slot; then a random greedy pass
keeps candidates that overlap no kept apple, until the count is reached.
"""

from __future__ import annotations

import numpy as np

from orchard.errors import InputError
from orchard.world.geometry import greedy_non_overlapping, wood_gap
from orchard.world.skeleton import Chain

APPLE_RADIUS_M = (0.035, 0.04)
CLEARANCE_M = 0.001  # minimum gap kept between an apple and wood or another apple
MIN_HEIGHT_M = 0.3  # lowest an apple's bottom may hang above the ground
_ROUNDS = 8
_MAX_BATCH = 20_000  # candidates drawn per round (bounds memory)
_MAX_PER_M = 80.0  # more apples per metre of fruiting wood than this never fit


def _candidates(
    rng: np.random.Generator, fruiting: list[Chain], count: int
) -> tuple[np.ndarray, np.ndarray]:
    a = np.vstack([c[0][:-1] for c in fruiting])
    b = np.vstack([c[0][1:] for c in fruiting])
    seg_r = np.concatenate([c[1] for c in fruiting])
    length = np.linalg.norm(b - a, axis=1)
    seg = rng.choice(len(a), size=count, p=length / length.sum())
    t = rng.uniform(0.0, 1.0, size=count)
    axis = a[seg] + t[:, None] * (b[seg] - a[seg])
    tangent = (b[seg] - a[seg]) / length[seg, None]
    azimuth = rng.uniform(0.0, 2.0 * np.pi, size=count)
    elevation = np.arcsin(rng.uniform(-1.0, 0.35, size=count))  # mostly below
    v = np.column_stack(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )
    v -= np.einsum("ij,ij->i", v, tangent)[:, None] * tangent
    norm = np.linalg.norm(v, axis=1)
    ok = norm > 1e-3
    v = v[ok] / norm[ok, None]
    radius = rng.uniform(*APPLE_RADIUS_M, size=count)[ok]
    stem = rng.uniform(0.002, 0.02, size=count)[ok]
    centre = axis[ok] + v * (seg_r[seg][ok] + radius + stem)[:, None]
    return centre, radius


def place_apples(
    rng: np.random.Generator,
    fruiting: list[Chain],
    wood: tuple[np.ndarray, np.ndarray, np.ndarray],
    n_apples: int,
    half_width_m: float | None,
    form: str,
    *,
    exact: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """``n_apples`` apple centres and radii on the fruiting chains (local frame).

    With ``exact=False`` fewer are returned when no more fit; otherwise that
    raises InputError.
    """
    xyz = np.zeros((0, 3))
    radius = np.zeros(0)
    if n_apples == 0:
        return xyz, radius
    if not fruiting:
        if not exact:
            return xyz, radius
        raise InputError(f"a {form} tree this narrow has no fruiting wood for {n_apples} apples")
    p0, p1, cap_r = wood
    fruit_m = sum(float(np.linalg.norm(np.diff(c[0], axis=0), axis=1).sum()) for c in fruiting)
    if exact and n_apples > _MAX_PER_M * fruit_m:
        raise InputError(
            f"could not hang n_apples={n_apples} on a {form} tree "
            f"({fruit_m:.1f} m of fruiting wood holds far fewer)"
        )
    for _ in range(_ROUNDS):
        need = n_apples - len(xyz)
        if need <= 0:
            break
        centre, r = _candidates(rng, fruiting, min(max(6 * need, 64), _MAX_BATCH))
        keep = r + MIN_HEIGHT_M <= centre[:, 2]
        if half_width_m is not None:
            keep &= np.abs(centre[:, 0]) + r <= half_width_m
        centre, r = centre[keep], r[keep]
        keep = wood_gap(centre, r, p0, p1, cap_r) >= CLEARANCE_M
        centre, r = centre[keep], r[keep]
        pool = np.vstack([xyz, centre])
        pool_r = np.concatenate([radius, r])
        chosen = greedy_non_overlapping(pool, pool_r, n_apples, margin_m=CLEARANCE_M)
        xyz, radius = pool[chosen], pool_r[chosen]
    if exact and len(xyz) < n_apples:
        raise InputError(
            f"could not hang n_apples={n_apples} on a {form} tree (room for about {len(xyz)})"
        )
    return xyz, radius
