"""fit_zones / Zoner: invariants, hand-solved cases, determinism, input errors."""

from __future__ import annotations

import numpy as np
import pytest
from zones_clouds import shell_cloud

from orchard.errors import InputError, PlanningError
from orchard.zones import Zoner, Zoning, check_zoning, fit_zones, min_enclosing_ball

CLOUDS = [
    (shell_cloud(120, (0.9, 0.5, 1.1), seed=0), 0.9),
    (shell_cloud(150, (1.2, 0.6, 1.3), seed=1), 1.2),
    (shell_cloud(90, (1.5, 1.5, 1.2), seed=2), 1.0),
]


def _assert_valid(xyz: np.ndarray, z: Zoning) -> None:
    assert z.labels.dtype == np.int64 and z.labels.shape == (len(xyz),)
    assert set(np.unique(z.labels)) == set(range(z.k))  # every apple in exactly one zone
    assert z.centers.shape == (z.k, 3) and z.radii_m.shape == (z.k,)
    for zone in range(z.k):
        m = z.members(zone)
        assert len(m) > 0 and np.all(np.diff(m) > 0)
        ball = min_enclosing_ball(xyz[m])
        assert ball.radius_m <= z.beta_m / 2 + 1e-9
        assert np.linalg.norm(xyz[m] - z.centers[zone], axis=1).max() <= z.beta_m / 2 + 1e-9
    first = [z.members(i)[0] for i in range(z.k)]
    assert first == sorted(first)
    assert 1 <= z.lower_bound <= z.k


@pytest.mark.parametrize(("xyz", "beta"), CLOUDS)
def test_both_methods_valid_and_cover_not_worse(xyz: np.ndarray, beta: float) -> None:
    hopp = fit_zones(xyz, beta, method="hopp")
    cover = fit_zones(xyz, beta)
    _assert_valid(xyz, hopp)
    _assert_valid(xyz, cover)
    assert cover.method == "cover" and hopp.method == "hopp"
    assert cover.k <= hopp.k
    assert cover.lower_bound == hopp.lower_bound


def test_two_far_clusters() -> None:
    rng = np.random.default_rng(4)
    pts = np.vstack([rng.normal(scale=0.1, size=(25, 3)), rng.normal(scale=0.1, size=(30, 3)) + 5])
    for method in ("cover", "hopp"):
        z = fit_zones(pts, 1.0, method=method)
        assert z.k == 2 == z.lower_bound
        assert z.lower_bound_proved and z.cover_optimal
        assert np.array_equal(z.labels, np.r_[np.zeros(25), np.ones(30)].astype(np.int64))


@pytest.mark.parametrize("m", [1, 3, 5])
def test_line_needs_exactly_m(m: int) -> None:
    # m groups of 5 points spanning 0.9 m, groups 1.3 m apart: m balls of diameter 1
    x = np.concatenate([np.linspace(0.0, 0.9, 5) + 2.2 * g for g in range(m)])
    pts = np.column_stack([x, np.zeros_like(x), np.full_like(x, 1.5)])
    z = fit_zones(pts, 1.0)
    assert z.k == m == z.lower_bound
    np.testing.assert_allclose(z.radii_m, 0.45)


def test_line_spacing_cover() -> None:
    x = np.arange(12) * 0.25  # 0 .. 2.75 with beta 1: three balls, and three pairwise-far apples
    pts = np.column_stack([x, np.zeros(12), np.zeros(12)])
    z = fit_zones(pts, 1.0)
    assert z.k == 3 == z.lower_bound


def test_single_apple() -> None:
    z = fit_zones(np.array([[1.0, 2.0, 3.0]]), 1.5)
    assert z.k == 1 and z.lower_bound == 1 and z.radii_m[0] == 0.0
    np.testing.assert_array_equal(z.centers[0], [1.0, 2.0, 3.0])


def test_duplicates_and_huge_beta() -> None:
    pts = np.repeat(shell_cloud(10, (0.3, 0.3, 0.3), seed=9), 3, axis=0)
    z = fit_zones(pts, 10.0)
    assert z.k == 1 and z.cover_optimal


def test_same_seed_same_arrays() -> None:
    xyz, beta = CLOUDS[1]
    for method in ("cover", "hopp"):
        a = fit_zones(xyz, beta, method=method, seed=3)
        b = fit_zones(xyz.copy(), beta, method=method, seed=3)
        assert np.array_equal(a.labels, b.labels)
        assert np.array_equal(a.centers, b.centers) and np.array_equal(a.radii_m, b.radii_m)
        assert a.lower_bound == b.lower_bound


def test_zoner_sklearn_style() -> None:
    xyz, beta = CLOUDS[0]
    zr = Zoner(beta, method="hopp", seed=1)
    assert zr.fit(xyz) is zr
    assert zr.zoning_.k == len(zr.centers_)
    assert np.array_equal(zr.labels_, zr.zoning_.labels)
    assert zr.lower_bound_ == zr.zoning_.lower_bound


def test_check_zoning_rejects_bad_zone() -> None:
    xyz, beta = CLOUDS[0]
    z = fit_zones(xyz, beta, method="hopp")
    merged = Zoning(
        method=z.method,
        beta_m=z.beta_m,
        centers=z.centers[:1],
        radii_m=z.radii_m[:1],
        labels=np.zeros(len(xyz), dtype=np.int64),
        lower_bound=1,
        lower_bound_proved=False,
        cover_optimal=False,
    )
    with pytest.raises(PlanningError, match="radius"):
        check_zoning(xyz, merged)


@pytest.mark.parametrize(
    ("xyz", "beta", "method", "text"),
    [
        (np.zeros((3, 3)), -1.0, "cover", "-1.0"),
        (np.zeros((3, 3)), 0.0, "cover", "0.0"),
        (np.zeros((3, 3)), float("nan"), "cover", "nan"),
        (np.zeros((3, 3)), float("inf"), "hopp", "inf"),
        (np.zeros((0, 3)), 1.0, "cover", "got 0"),
        (np.zeros((4, 2)), 1.0, "cover", "(4, 2)"),
        (np.zeros(3), 1.0, "cover", "(3,)"),
        (np.array([[0.0, 0.0, 0.0], [np.nan, 1.0, 0.0]]), 1.0, "cover", "nan"),
        (np.array([[np.inf, 0.0, 0.0]]), 1.0, "cover", "inf"),
        (np.zeros((3, 3)), 1.0, "kmeans", "'kmeans'"),
    ],
)
def test_bad_inputs(xyz: np.ndarray, beta: float, method: str, text: str) -> None:
    with pytest.raises(InputError) as info:
        fit_zones(xyz, beta, method=method)
    assert text in str(info.value)
    if method == "kmeans":
        assert "cover" in str(info.value) and "hopp" in str(info.value)
