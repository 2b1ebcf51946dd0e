"""Clip line segments to an axis-aligned box (Liang-Barsky), for 3D views that do not clip."""

from __future__ import annotations

import numpy as np


def clip_segments(segments: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The parts of segments ``(n, 2, d)`` inside the box ``lo..hi``; segments wholly
    outside are dropped. Returns ``(m, 2, d)`` with ``m <= n``, in input order."""
    seg = np.asarray(segments, dtype=np.float64)
    if seg.size == 0:
        return seg.reshape(0, 2, seg.shape[-1] if seg.ndim == 3 else 3)
    p0, d = seg[:, 0], seg[:, 1] - seg[:, 0]
    t0 = np.zeros(len(seg))
    t1 = np.ones(len(seg))
    keep = np.ones(len(seg), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for axis in range(seg.shape[2]):
            da = d[:, axis]
            parallel = da == 0
            outside = parallel & ((p0[:, axis] < lo[axis]) | (p0[:, axis] > hi[axis]))
            keep &= ~outside
            ta = (lo[axis] - p0[:, axis]) / da
            tb = (hi[axis] - p0[:, axis]) / da
            enter = np.where(parallel, -np.inf, np.minimum(ta, tb))
            leave = np.where(parallel, np.inf, np.maximum(ta, tb))
            t0 = np.maximum(t0, enter)
            t1 = np.minimum(t1, leave)
    keep &= t0 <= t1
    a = p0[keep] + t0[keep, None] * d[keep]
    b = p0[keep] + t1[keep, None] * d[keep]
    return np.stack([a, b], axis=1)
