"""Minimum enclosing ball: hand cases and agreement with brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.zones.ball import Ball, min_enclosing_ball


def _circumsphere(s: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Smallest sphere through 2..4 points by least squares in their affine hull."""
    a = s[1:] - s[0]
    g = a @ a.T
    if abs(np.linalg.det(g)) < 1e-12 * np.prod(np.diag(g)) or np.any(np.diag(g) == 0):
        return None
    lam = np.linalg.solve(g, 0.5 * np.diag(g))
    c = s[0] + lam @ a
    return c, float(np.linalg.norm(c - s[0]))


def _brute_radius(p: np.ndarray, max_support: int = 4) -> float:
    best = np.inf
    for size in range(2, max_support + 1):
        for idx in itertools.combinations(range(len(p)), size):
            found = _circumsphere(p[list(idx)])
            if found is None:
                continue
            c, r = found
            if r < best and np.all(np.linalg.norm(p - c, axis=1) <= r + 1e-9):
                best = r
    return float(best)


def _assert_encloses(p: np.ndarray, b: Ball) -> None:
    assert np.all(np.linalg.norm(p - b.center, axis=1) <= b.radius_m + 1e-12)


def test_single_point() -> None:
    b = min_enclosing_ball(np.array([[1.0, 2.0, 3.0]]))
    assert b.radius_m == 0.0
    assert np.array_equal(b.center, [1.0, 2.0, 3.0])


def test_two_points_midpoint() -> None:
    b = min_enclosing_ball(np.array([[0.0, 0.0, 0.0], [2.0, 4.0, -6.0]]))
    np.testing.assert_allclose(b.center, [1.0, 2.0, -3.0])
    assert b.radius_m == pytest.approx(np.sqrt(14.0))


def test_equilateral_triangle() -> None:
    t = np.array([[1.0, 0.0, 0.0], [-0.5, np.sqrt(3) / 2, 0.0], [-0.5, -np.sqrt(3) / 2, 0.0]])
    b = min_enclosing_ball(t + 5.0)
    np.testing.assert_allclose(b.center, [5.0, 5.0, 5.0], atol=1e-12)
    assert b.radius_m == pytest.approx(1.0)


def test_obtuse_triangle_uses_longest_edge() -> None:
    t = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [2.0, 0.5, 0.0]])
    b = min_enclosing_ball(t)
    np.testing.assert_allclose(b.center, [2.0, 0.0, 0.0], atol=1e-12)
    assert b.radius_m == pytest.approx(2.0)


def test_regular_tetrahedron() -> None:
    tet = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    b = min_enclosing_ball(np.vstack([tet, np.zeros((1, 3))]))
    np.testing.assert_allclose(b.center, 0.0, atol=1e-12)
    assert b.radius_m == pytest.approx(np.sqrt(3.0))


def test_cube_corners_cospherical() -> None:
    cube = np.array(list(itertools.product([0.0, 1.0], repeat=3)))
    b = min_enclosing_ball(cube)
    np.testing.assert_allclose(b.center, 0.5, atol=1e-12)
    assert b.radius_m == pytest.approx(np.sqrt(3.0) / 2)


def test_duplicates_and_coplanar() -> None:
    rng = np.random.default_rng(3)
    flat = np.column_stack([rng.uniform(-1, 1, (22, 2)), np.zeros(22)])
    pts = np.vstack([flat, flat[:10], flat[:10]])
    b = min_enclosing_ball(pts)
    _assert_encloses(pts, b)
    assert b.center[2] == pytest.approx(0.0, abs=1e-12)
    assert b.radius_m == pytest.approx(_brute_radius(flat, max_support=3), rel=1e-9)
    all_same = np.repeat([[0.3, -0.2, 7.0]], 25, axis=0)
    b2 = min_enclosing_ball(all_same)
    assert b2.radius_m == 0.0


def test_collinear_points() -> None:
    x = np.linspace(-3.0, 5.0, 17)
    pts = np.column_stack([x, 2 * x, -x])
    b = min_enclosing_ball(pts[::-1])
    np.testing.assert_allclose(b.center, [1.0, 2.0, -1.0], atol=1e-12)
    assert b.radius_m == pytest.approx(4.0 * np.sqrt(6.0))


@pytest.mark.parametrize("seed", range(40))
def test_agrees_with_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 9))
    pts = rng.normal(size=(n, 3)) * rng.uniform(0.1, 3.0, size=3)
    b = min_enclosing_ball(pts)
    _assert_encloses(pts, b)
    assert b.radius_m == pytest.approx(_brute_radius(pts), rel=1e-9)


def test_grid_points_agree_with_brute_force() -> None:
    grid = np.array(list(itertools.product([0.0, 1.0, 2.0], [0.0, 1.0], [0.0, 0.5])))
    b = min_enclosing_ball(grid)
    _assert_encloses(grid, b)
    assert b.radius_m == pytest.approx(_brute_radius(grid), rel=1e-9)


def test_large_cloud_encloses_and_is_tight() -> None:
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(3000, 3)) + 100.0
    b = min_enclosing_ball(pts)
    _assert_encloses(pts, b)
    d = np.linalg.norm(pts - b.center, axis=1)
    on_surface = np.sum(d >= b.radius_m * (1 - 1e-9))
    assert 2 <= on_surface <= 4
    assert b.radius_m == pytest.approx(_brute_radius(pts[d >= b.radius_m * (1 - 1e-9)]), rel=1e-9)


def test_order_independent_radius_and_deterministic() -> None:
    rng = np.random.default_rng(11)
    pts = rng.uniform(-1, 1, size=(200, 3))
    b1 = min_enclosing_ball(pts)
    b2 = min_enclosing_ball(pts[::-1])
    b3 = min_enclosing_ball(pts)
    assert b1.radius_m == pytest.approx(b2.radius_m, rel=1e-9)
    assert np.array_equal(b1.center, b3.center) and b1.radius_m == b3.radius_m


@pytest.mark.parametrize(
    ("bad", "text"),
    [
        (np.zeros((0, 3)), "got 0"),
        (np.zeros((3, 2)), "(3, 2)"),
        (np.array([[0.0, np.nan, 0.0]]), "NaN"),
    ],
)
def test_bad_input(bad: np.ndarray, text: str) -> None:
    with pytest.raises(InputError) as info:
        min_enclosing_ball(bad)
    assert text in str(info.value)
