"""Wood as tapered chains of capsules, grown in a tree's local frame.

A chain is a polyline ``points`` (k + 1, 3) with one radius per segment
(k,), non-increasing outward. The :class:`Skeleton` collects chains, clips
them to a half width along x (the tree's slot in a row) and remembers which
chains bear fruit. Local frame: the trunk base is the origin, z is up.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

Chain = tuple[np.ndarray, np.ndarray]

_MIN_SEGMENT_M = 0.01


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` scaled to length one (``v`` must not be zero)."""
    return v / np.linalg.norm(v)


def direction(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from an azimuth about z (from +x) and an elevation above horizontal."""
    ce = np.cos(elevation)
    return np.array([ce * np.cos(azimuth), ce * np.sin(azimuth), np.sin(elevation)])


def grow_chain(
    rng: np.random.Generator,
    start: np.ndarray,
    heading: np.ndarray,
    length_m: float,
    radius_m: tuple[float, float],
    n_seg: int,
    *,
    droop: float = 0.0,
    wobble: float = 0.0,
) -> Chain:
    """A chain from ``start`` along ``heading`` that bends by ``droop`` (down) and ``wobble``.

    ``radius_m`` is (first segment, last segment); radii taper linearly.
    """
    noise = rng.normal(0.0, wobble, size=(n_seg, 3)) if wobble > 0 else np.zeros((n_seg, 3))
    step = length_m / n_seg
    d = unit(np.asarray(heading, dtype=np.float64))
    points = np.empty((n_seg + 1, 3))
    points[0] = start
    for i in range(n_seg):
        if i:
            d = unit(d + noise[i] - np.array([0.0, 0.0, droop]))
        points[i + 1] = points[i] + d * step
    return points, np.linspace(radius_m[0], radius_m[1], n_seg)


def point_on_chain(chain: Chain, s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Point, unit tangent and radius at arc-length fraction ``s`` in [0, 1] of a chain."""
    points, radii = chain
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    target = float(np.clip(s, 0.0, 1.0)) * cum[-1]
    i = int(min(np.searchsorted(cum, target, side="right") - 1, len(seg) - 1))
    t = (target - cum[i]) / seg[i] if seg[i] > 0 else 0.0
    p = points[i] + t * (points[i + 1] - points[i])
    return p, unit(points[i + 1] - points[i]), float(radii[i])


def chain_length(chain: Chain) -> float:
    """Length of a chain's axis."""
    return float(np.linalg.norm(np.diff(chain[0], axis=0), axis=1).sum())


def clip_chain(chain: Chain, half_width_m: float | None) -> Chain | None:
    """The chain cut where a segment's surface would leave ``|x| <= half_width_m``.

    Returns None when nothing of at least 1 cm is left.
    """
    if half_width_m is None:
        return chain
    points, radii = chain
    kept = [points[0]]
    for i in range(len(radii)):
        limit = half_width_m - radii[i]
        a, b = kept[-1], points[i + 1]
        if abs(a[0]) > limit:
            break
        if abs(b[0]) <= limit:
            kept.append(b)
            continue
        edge = limit if b[0] > 0 else -limit
        t = (edge - a[0]) / (b[0] - a[0])
        cut = a + t * (b - a)
        cut[0] = edge
        if np.linalg.norm(cut - a) >= _MIN_SEGMENT_M:
            kept.append(cut)
        break
    if len(kept) < 2:
        return None
    return np.asarray(kept), radii[: len(kept) - 1].copy()


@dataclass
class Skeleton:
    """Capsules of one tree under construction, with the chains that bear fruit."""

    half_width_m: float | None = None
    chains: list[Chain] = field(default_factory=list)
    fruiting: list[Chain] = field(default_factory=list)
    grown_fruit_m: float = 0.0  # fruiting length before clipping
    kept_fruit_m: float = 0.0  # fruiting length after clipping

    def add(self, chain: Chain, *, fruiting: bool = False) -> Chain | None:
        """Clip and keep a chain; returns the kept chain (None when clipped away)."""
        kept = clip_chain(chain, self.half_width_m)
        if fruiting:
            self.grown_fruit_m += chain_length(chain)
        if kept is not None:
            self.chains.append(kept)
            if fruiting:
                self.fruiting.append(kept)
                self.kept_fruit_m += chain_length(kept)
        return kept

    def capsules(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All capsules as ``(p0, p1, radius)`` arrays."""
        if not self.chains:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
        p0 = np.vstack([c[0][:-1] for c in self.chains])
        p1 = np.vstack([c[0][1:] for c in self.chains])
        r = np.concatenate([c[1] for c in self.chains])
        return p0, p1, r
