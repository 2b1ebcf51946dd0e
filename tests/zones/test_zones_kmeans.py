"""Distance-constrained k-means (method "hopp")."""

from __future__ import annotations

import numpy as np
from zones_clouds import shell_cloud

from orchard.zones.ball import min_enclosing_ball
from orchard.zones.hk import hegselmann_krause
from orchard.zones.kmeans import constrained_kmeans, split_wide_zones


def _max_radius(xyz: np.ndarray, labels: np.ndarray) -> float:
    return max(min_enclosing_ball(xyz[labels == z]).radius_m for z in range(labels.max() + 1))


def test_zones_respect_radius_on_shell() -> None:
    pts = shell_cloud(150, (1.0, 0.6, 1.2), seed=1)
    beta = 0.9
    res = constrained_kmeans(pts, beta, hegselmann_krause(pts, beta / 2).centers)
    assert _max_radius(pts, res.labels) <= beta / 2 + 1e-9
    counts = np.bincount(res.labels)
    assert np.all(counts > 0)


def test_too_few_centres_open_new_zones() -> None:
    pts = np.array([[0.0, 0, 0], [0.1, 0, 0], [4.0, 0, 0], [8.0, 0, 0]])
    res = constrained_kmeans(pts, 1.0, np.array([[0.05, 0.0, 0.0]]))
    assert np.array_equal(res.labels, [0, 0, 1, 2])


def test_split_wide_zones_until_valid() -> None:
    x = np.linspace(0.0, 3.0, 16)
    pts = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    labels, splits = split_wide_zones(pts, np.zeros(16, dtype=np.int64), 0.5)
    assert splits >= 3
    assert _max_radius(pts, labels) <= 0.5 + 1e-9
    first = [np.flatnonzero(labels == z)[0] for z in range(labels.max() + 1)]
    assert first == sorted(first)
