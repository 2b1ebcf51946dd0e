"""Shoulder positions on the outside of the canopy.

A zone's enclosing-ball centre usually lies inside the canopy, where branches
block both the arm's approach and the shoulder's moves. Any point within
``beta/2`` of all of the zone's apples serves the zone equally, so we slide the
centre along the direction out of the canopy (towards the aisle, or away from a
free-standing tree's trunk) as far as every apple stays in reach.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

REACH_SLACK_M = 0.02
SLIDE_FRACTIONS = (1.0, 0.5)


def max_slide_m(center: np.ndarray, apples: np.ndarray, radius_m: float, u: np.ndarray) -> float:
    """Largest ``t >= 0`` with every apple within ``radius_m`` of ``center + t u`` (|u| = 1)."""
    d = center - apples  # (n, 3)
    b = d @ u
    c = np.einsum("ij,ij->i", d, d) - radius_m * radius_m
    disc = b * b - c
    if np.any(disc < 0):
        return 0.0
    t = -b + np.sqrt(disc)  # the larger root of t^2 + 2 b t + c = 0
    return float(max(0.0, t.min()))


def outward_direction(center: np.ndarray, tree_base: np.ndarray, side: str) -> np.ndarray:
    """Out of the canopy: towards the side's aisle in a row, radially for a free tree."""
    if side == "south":
        return np.array([0.0, -1.0, 0.0])
    if side == "north":
        return np.array([0.0, 1.0, 0.0])
    v = np.array([center[0] - tree_base[0], center[1] - tree_base[1], 0.0])
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-9 else np.array([0.0, -1.0, 0.0])


def slide_out(
    center: np.ndarray, apples: np.ndarray, beta_m: float, tree_base: np.ndarray, side: str
) -> np.ndarray:
    """The zone centre moved out of the canopy as far as all its apples stay in reach."""
    u = outward_direction(center, tree_base, side)
    radius = beta_m / 2.0 - REACH_SLACK_M
    if radius <= 0 or np.any(np.linalg.norm(apples - center, axis=1) > radius):
        return center
    return center + max_slide_m(center, apples, radius, u) * u


def _directions(u: np.ndarray) -> list[np.ndarray]:
    """``u`` first, then eight directions 45 degrees off it (deterministic order)."""
    a = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(u, a)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    out = [u]
    for k in range(8):
        phi = k * np.pi / 4.0
        v = u + np.cos(phi) * e1 + np.sin(phi) * e2
        out.append(v / np.linalg.norm(v))
    return out


def best_center(
    center: np.ndarray,
    apples: np.ndarray,
    beta_m: float,
    tree_base: np.ndarray,
    side: str,
    score: Callable[[np.ndarray], int],
    lo: np.ndarray,
    hi: np.ndarray,
) -> np.ndarray:
    """Among centres slid from ``center`` out along directions of the outer half-space
    (all apples kept in reach, inside the box ``lo..hi``), the one that ``score`` (e.g.
    apples the arm reaches with a clear approach) rates highest; earlier wins ties."""
    u = outward_direction(center, tree_base, side)
    radius = beta_m / 2.0 - REACH_SLACK_M
    if radius <= 0 or np.any(np.linalg.norm(apples - center, axis=1) > radius):
        return center
    best, best_score = center, -1
    for v in _directions(u):
        t_max = max_slide_m(center, apples, radius, v)
        for f in SLIDE_FRACTIONS:
            c = center + f * t_max * v
            if np.any(c < lo) or np.any(c > hi):
                continue
            s = score(c)
            if s > best_score:
                best, best_score = c, s
            if best_score == len(apples):
                return best
    return best
