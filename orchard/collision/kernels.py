"""Compiled geometry kernels (numba) of the reach oracle and the fast move checker:
many capsules, with axis-aligned box culling.

A sphere of radius ``r`` swept along a segment touches a capsule (axis ``p0 -> p1``,
radius ``R``) exactly when the distance between the two segments is at most ``R + r``.
The kernels answer that for many segments at once; every number is float64 and the
loops run in a fixed order, so results do not depend on the machine's threads.
``r`` may be negative: the test then asks whether the segment passes deeper than
``-r`` inside the capsule (used by the certified bound, see
:mod:`orchard.reach.bounds`).
"""

from __future__ import annotations

import numba
import numpy as np

_PARALLEL_EPS = 1e-12


@numba.njit(cache=True, nogil=True)
def _from_shoulder_dist2(
    ux: float,
    uy: float,
    uz: float,
    a: float,
    rx: float,
    ry: float,
    rz: float,
    d2x: float,
    d2y: float,
    d2z: float,
    e: float,
    f: float,
) -> float:
    """Squared distance between the segment ``s -> s + u`` (``a = u.u``) and the segment
    ``p0 -> p0 + d2`` (``r = s - p0``, ``e = d2.d2``, ``f = d2.r``), given the terms
    that depend on one segment only (Ericson 5.1.9): :func:`reach_matrix` computes those
    once per shoulder and capsule, :func:`_seg_seg_dist2` per call."""
    if a <= 0.0 and e <= 0.0:
        return rx * rx + ry * ry + rz * rz
    if a <= 0.0:
        s = 0.0
        t = min(max(f / e, 0.0), 1.0)
    else:
        c = ux * rx + uy * ry + uz * rz
        if e <= 0.0:
            t = 0.0
            s = min(max(-c / a, 0.0), 1.0)
        else:
            b = ux * d2x + uy * d2y + uz * d2z
            denom = a * e - b * b
            if denom > _PARALLEL_EPS * a * e:
                s = min(max((b * f - c * e) / denom, 0.0), 1.0)
            else:
                s = 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((b - c) / a, 0.0), 1.0)
    qx = rx + s * ux - t * d2x
    qy = ry + s * uy - t * d2y
    qz = rz + s * uz - t * d2z
    return qx * qx + qy * qy + qz * qz


@numba.njit(cache=True, nogil=True)
def _seg_seg_dist2(
    ax: float,
    ay: float,
    az: float,
    bx: float,
    by: float,
    bz: float,
    cx: float,
    cy: float,
    cz: float,
    dx: float,
    dy: float,
    dz: float,
) -> float:
    """Squared distance between segments ``a -> b`` and ``c -> d`` (Ericson 5.1.9)."""
    d1x, d1y, d1z = bx - ax, by - ay, bz - az
    d2x, d2y, d2z = dx - cx, dy - cy, dz - cz
    rx, ry, rz = ax - cx, ay - cy, az - cz
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    return _from_shoulder_dist2(d1x, d1y, d1z, a, rx, ry, rz, d2x, d2y, d2z, e, f)


@numba.njit(cache=True, nogil=True)
def segment_clear(
    ax: float,
    ay: float,
    az: float,
    bx: float,
    by: float,
    bz: float,
    r: float,
    cap_p0: np.ndarray,
    cap_p1: np.ndarray,
    cap_r: np.ndarray,
    cap_lo: np.ndarray,
    cap_hi: np.ndarray,
) -> bool:
    """Segment ``a -> b`` swept by a sphere of radius ``r`` keeps a gap of more than zero to
    every capsule (boxes ``cap_lo``/``cap_hi`` include the radius); plain floats in."""
    rr = max(r, 0.0)
    lox, hix = min(ax, bx) - rr, max(ax, bx) + rr
    loy, hiy = min(ay, by) - rr, max(ay, by) + rr
    loz, hiz = min(az, bz) - rr, max(az, bz) + rr
    for k in range(cap_p0.shape[0]):
        if cap_lo[k, 0] > hix or cap_hi[k, 0] < lox:
            continue
        if cap_lo[k, 1] > hiy or cap_hi[k, 1] < loy:
            continue
        if cap_lo[k, 2] > hiz or cap_hi[k, 2] < loz:
            continue
        lim = cap_r[k] + r
        if lim <= 0.0:
            continue
        d2 = _seg_seg_dist2(
            ax, ay, az, bx, by, bz,
            cap_p0[k, 0], cap_p0[k, 1], cap_p0[k, 2], cap_p1[k, 0], cap_p1[k, 1], cap_p1[k, 2],
        )  # fmt: skip
        if d2 <= lim * lim:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def segments_clear(
    seg_a: np.ndarray,
    seg_b: np.ndarray,
    radius_m: np.ndarray,
    cap_p0: np.ndarray,
    cap_p1: np.ndarray,
    cap_r: np.ndarray,
    cap_lo: np.ndarray,
    cap_hi: np.ndarray,
) -> np.ndarray:
    """``(p,)`` bools: segment ``seg_a[i] -> seg_b[i]`` swept by a sphere of ``radius_m[i]``
    keeps a gap of more than zero to every capsule. ``cap_lo``/``cap_hi`` are the capsules'
    bounding boxes (radius included)."""
    p = seg_a.shape[0]
    out = np.ones(p, dtype=np.bool_)
    for i in range(p):
        out[i] = segment_clear(
            seg_a[i, 0], seg_a[i, 1], seg_a[i, 2], seg_b[i, 0], seg_b[i, 1], seg_b[i, 2],
            radius_m[i], cap_p0, cap_p1, cap_r, cap_lo, cap_hi,
        )  # fmt: skip
    return out


@numba.njit(cache=True, nogil=True)
def reach_matrix(
    shoulders: np.ndarray,
    apples: np.ndarray,
    apple_radius_m: np.ndarray,
    reach_m: float,
    stop_m: float,
    radius_m: float,
    cap_p0: np.ndarray,
    cap_p1: np.ndarray,
    cap_r: np.ndarray,
    cap_lo: np.ndarray,
    cap_hi: np.ndarray,
) -> np.ndarray:
    """``(m, n)`` bools: apple ``j`` lies within ``reach_m`` of shoulder ``i`` and the arm's
    sweep (a sphere of ``radius_m``) from the shoulder to the approach end (``stop_m`` plus
    the apple's radius short of its centre, see
    :func:`orchard.collision.reach.approach_ends`) keeps a gap of more than zero to every
    capsule: the answers of :func:`segment_clear` on every pair. Per shoulder, the apples
    within reach are gathered first; then each capsule whose box meets the box of all
    the shoulder's sweeps (apples lie mostly to one side of a shoulder, so this box is
    far smaller than the reach's) is tested against the sweeps still clear whose boxes
    meet its own, so the cost grows with the wood near a shoulder, not with the tree's,
    and the terms of the distance that depend on the shoulder and the capsule only are
    computed once."""
    m, n, k_all = shoulders.shape[0], apples.shape[0], cap_p0.shape[0]
    out = np.zeros((m, n), dtype=np.bool_)
    reach2 = reach_m * reach_m
    rr = max(radius_m, 0.0)
    idx = np.empty(n, dtype=np.int64)
    ux, uy, uz, ua = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    lox, loy, loz = np.empty(n), np.empty(n), np.empty(n)
    hix, hiy, hiz = np.empty(n), np.empty(n), np.empty(n)
    clear = np.empty(n, dtype=np.bool_)
    meets = np.empty(n, dtype=np.bool_)
    for i in range(m):
        sx, sy, sz = shoulders[i, 0], shoulders[i, 1], shoulders[i, 2]
        q = 0
        for j in range(n):
            dx, dy, dz = apples[j, 0] - sx, apples[j, 1] - sy, apples[j, 2] - sz
            dist2 = dx * dx + dy * dy + dz * dz
            if dist2 > reach2:
                continue
            dist = np.sqrt(dist2)
            keep = dist - stop_m - apple_radius_m[j]
            frac = keep / dist if keep > 0.0 and dist > 0.0 else 0.0
            bx, by, bz = sx + dx * frac, sy + dy * frac, sz + dz * frac
            idx[q] = j
            ux[q], uy[q], uz[q] = bx - sx, by - sy, bz - sz
            ua[q] = ux[q] * ux[q] + uy[q] * uy[q] + uz[q] * uz[q]
            lox[q], hix[q] = min(sx, bx) - rr, max(sx, bx) + rr
            loy[q], hiy[q] = min(sy, by) - rr, max(sy, by) + rr
            loz[q], hiz[q] = min(sz, bz) - rr, max(sz, bz) + rr
            clear[q] = True
            q += 1
        if q == 0:
            continue
        # the box of every sweep of this shoulder: a capsule missing it meets none
        all_lox, all_loy, all_loz = lox[:q].min(), loy[:q].min(), loz[:q].min()
        all_hix, all_hiy, all_hiz = hix[:q].max(), hiy[:q].max(), hiz[:q].max()
        for k in range(k_all):
            clo0, clo1, clo2 = cap_lo[k, 0], cap_lo[k, 1], cap_lo[k, 2]
            chi0, chi1, chi2 = cap_hi[k, 0], cap_hi[k, 1], cap_hi[k, 2]
            if clo0 > all_hix or chi0 < all_lox:
                continue
            if clo1 > all_hiy or chi1 < all_loy:
                continue
            if clo2 > all_hiz or chi2 < all_loz:
                continue
            lim = cap_r[k] + radius_m
            if lim <= 0.0:
                continue
            lim2 = lim * lim
            rx, ry, rz = sx - cap_p0[k, 0], sy - cap_p0[k, 1], sz - cap_p0[k, 2]
            d2x = cap_p1[k, 0] - cap_p0[k, 0]
            d2y = cap_p1[k, 1] - cap_p0[k, 1]
            d2z = cap_p1[k, 2] - cap_p0[k, 2]
            e = d2x * d2x + d2y * d2y + d2z * d2z
            f = d2x * rx + d2y * ry + d2z * rz
            for t in range(q):
                meets[t] = (
                    (clo0 <= hix[t]) & (chi0 >= lox[t]) & (clo1 <= hiy[t])
                    & (chi1 >= loy[t]) & (clo2 <= hiz[t]) & (chi2 >= loz[t])
                )  # fmt: skip
            for t in range(q):
                if meets[t] and clear[t]:
                    d2 = _from_shoulder_dist2(
                        ux[t], uy[t], uz[t], ua[t], rx, ry, rz, d2x, d2y, d2z, e, f
                    )
                    if d2 <= lim2:
                        clear[t] = False
        for t in range(q):
            out[i, idx[t]] = clear[t]
    return out
