"""Seeded synthetic apple clouds for the zone tests."""

from __future__ import annotations

import numpy as np


def shell_cloud(
    n: int, radii: tuple[float, float, float], seed: int, thickness: float = 0.3
) -> np.ndarray:
    """``n`` apples in an ellipsoidal shell (outer semi-axes ``radii``), centre 2.5 m up."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    s = 1.0 - thickness * rng.uniform(size=(n, 1))
    return np.array([0.0, 0.0, 2.5]) + d * s * np.asarray(radii)
