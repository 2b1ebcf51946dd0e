"""Hegselmann-Krause dynamics."""

from __future__ import annotations

import numpy as np

from orchard.zones.hk import hegselmann_krause


def test_two_far_clusters_reach_their_means() -> None:
    rng = np.random.default_rng(0)
    a = rng.normal(scale=0.05, size=(20, 3))
    b = rng.normal(scale=0.05, size=(15, 3)) + [5.0, 0.0, 0.0]
    pts = np.vstack([a, b])
    res = hegselmann_krause(pts, 0.5)
    assert res.k == 2 and res.converged
    np.testing.assert_allclose(res.centers[0], a.mean(axis=0), atol=1e-9)
    np.testing.assert_allclose(res.centers[1], b.mean(axis=0), atol=1e-9)
    assert np.array_equal(res.labels, np.r_[np.zeros(20), np.ones(15)].astype(np.int64))


def test_isolated_points_stay_put() -> None:
    pts = np.array([[0.0, 0, 0], [3.0, 0, 0], [0, 3.0, 0]])
    res = hegselmann_krause(pts, 1.0)
    assert res.k == 3
    np.testing.assert_allclose(res.centers, pts)
    assert res.iterations == 1


def test_chain_contracts_and_is_deterministic() -> None:
    x = np.linspace(0.0, 2.0, 21)
    pts = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    r1 = hegselmann_krause(pts, 0.5)
    r2 = hegselmann_krause(pts, 0.5)
    assert r1.k < len(pts)
    assert np.array_equal(r1.centers, r2.centers) and np.array_equal(r1.labels, r2.labels)
    # opinions are means of apples: they stay inside the hull
    assert np.all((r1.centers[:, 0] >= 0.0) & (r1.centers[:, 0] <= 2.0))
    # labels numbered by smallest apple index
    first = [np.flatnonzero(r1.labels == z)[0] for z in range(r1.k)]
    assert first == sorted(first)


def test_budget_stops_unconverged() -> None:
    x = np.linspace(0.0, 3.0, 31)
    pts = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    res = hegselmann_krause(pts, 0.35, max_iterations=1)
    assert res.iterations == 1 and not res.converged
