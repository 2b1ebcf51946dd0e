"""The HOPP paper's baseline "Method 2": a greedy nearest-apple walk.

Start at a given apple and always go to the nearest unpicked apple (ties: lowest
index). Measured on the walk, with zones from stage 1: how often consecutive apples
lie in different zones (each such step is a shoulder move), the distance between the
centres of those consecutive different zones, and the apple-to-apple distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchard.errors import InputError


@dataclass(frozen=True, eq=False)
class Method2Run:
    """One Method 2 walk.

    ``order``: apple indices in picking order. ``zone_changes``: steps between apples of
    different zones (= shoulder moves). ``shoulder_path_m``: sum of the distances between
    the centres of consecutive different zones. ``arm_path_m``: sum of apple-to-apple
    distances along the walk.
    """

    order: np.ndarray
    zone_changes: int
    shoulder_path_m: float
    arm_path_m: float


def method2(xyz: np.ndarray, labels: np.ndarray, centers: np.ndarray, start: int) -> Method2Run:
    """The nearest-unpicked-apple walk from apple ``start``.

    ``xyz``: (n, 3) apple positions; ``labels``: (n,) zone index of every apple;
    ``centers``: (k, 3) zone centres.
    """
    pts, lab, cen = _validated(xyz, labels, centers)
    n = pts.shape[0]
    if isinstance(start, bool) or not isinstance(start, int | np.integer) or not 0 <= start < n:
        raise InputError(f"start must be an apple index in [0, {n - 1}], got {start!r}")
    return _walk(pts, lab, cen, int(start))


def method2_runs(
    xyz: np.ndarray, labels: np.ndarray, centers: np.ndarray, n_runs: int = 30, seed: int = 0
) -> list[Method2Run]:
    """``n_runs`` walks from start apples drawn uniformly (with replacement) from ``seed``."""
    pts, lab, cen = _validated(xyz, labels, centers)
    if isinstance(n_runs, bool) or not isinstance(n_runs, int | np.integer) or n_runs < 0:
        raise InputError(f"n_runs must be an integer >= 0, got {n_runs!r}")
    starts = np.random.default_rng(seed).integers(0, pts.shape[0], size=int(n_runs))
    return [_walk(pts, lab, cen, int(s)) for s in starts]


def _walk(pts: np.ndarray, lab: np.ndarray, cen: np.ndarray, start: int) -> Method2Run:
    n = pts.shape[0]
    free = np.ones(n, dtype=bool)
    order = np.empty(n, dtype=np.int64)
    arm = 0.0
    v = start
    for k in range(n):
        order[k] = v
        free[v] = False
        if k == n - 1:
            break
        d = np.linalg.norm(pts - pts[v], axis=1)
        d[~free] = np.inf
        nxt = int(np.argmin(d))  # first minimum: lowest index on ties
        arm += float(d[nxt])
        v = nxt
    zones = lab[order]
    change = zones[1:] != zones[:-1]
    a, b = zones[:-1][change], zones[1:][change]
    shoulder = float(np.linalg.norm(cen[a] - cen[b], axis=1).sum())
    return Method2Run(
        order=order, zone_changes=int(change.sum()), shoulder_path_m=shoulder, arm_path_m=arm
    )


def _validated(
    xyz: np.ndarray, labels: np.ndarray, centers: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    pts = np.asarray(xyz, dtype=np.float64)
    cen = np.asarray(centers, dtype=np.float64)
    lab_raw = np.asarray(labels)
    if pts.ndim != 2 or pts.shape[0] == 0 or pts.shape[1] != 3:
        raise InputError(f"xyz must be a non-empty (n, 3) array, got shape {pts.shape}")
    if cen.ndim != 2 or cen.shape[0] == 0 or cen.shape[1] != 3:
        raise InputError(f"centers must be a non-empty (k, 3) array, got shape {cen.shape}")
    if not (np.isfinite(pts).all() and np.isfinite(cen).all()):
        raise InputError("xyz and centers must be finite")
    if lab_raw.shape != (pts.shape[0],) or not np.issubdtype(lab_raw.dtype, np.integer):
        raise InputError(
            f"labels must be {pts.shape[0]} integer zone indices, got shape {lab_raw.shape} "
            f"dtype {lab_raw.dtype}"
        )
    lab = lab_raw.astype(np.int64)
    bad = (lab < 0) | (lab >= cen.shape[0])
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"labels[{i}] = {lab[i]} is not a zone index in [0, {cen.shape[0] - 1}]")
    return pts, lab, cen
