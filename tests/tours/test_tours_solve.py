"""solve_tour / tour_of_points: input checks, trivial sizes, invariants, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.tours import EXACT_MAX_NODES, Tour, solve_tour, tour_length, tour_of_points


def _points(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).random((n, 3)) * [5.0, 1.0, 4.0]


@pytest.mark.parametrize(
    ("dist", "kwargs", "match"),
    [
        (np.zeros((0, 0)), {}, "at least one node"),
        (np.zeros((2, 3)), {}, "square"),
        (np.array([[0.0, np.nan], [np.nan, 0.0]]), {}, "finite"),
        (np.array([[0.0, np.inf], [np.inf, 0.0]]), {}, "finite"),
        (np.array([[0.0, -1.0], [-1.0, 0.0]]), {}, ">= 0"),
        (np.array([[0.0, 1.0], [2.0, 0.0]]), {}, "symmetric"),
        (np.zeros((3, 3)), {"start": 3}, "start must be in"),
        (np.zeros((3, 3)), {"end": -1}, "end must be in"),
        (np.zeros((3, 3)), {"closed": True, "end": 1}, "no separate end"),
        (np.zeros((3, 3)), {"start": 1, "end": 1}, "must differ"),
        (np.zeros((3, 3)), {"effort": -1}, "effort"),
        (np.zeros((3, 3)), {"start": 1.0}, "node index"),
    ],
)
def test_bad_input_raises_input_error(dist, kwargs, match):
    with pytest.raises(InputError, match=match):
        solve_tour(dist, **kwargs)


def test_trivial_sizes():
    one = solve_tour(np.zeros((1, 1)), closed=True)
    assert one.order.tolist() == [0] and one.length == 0.0 and one.proved_optimal
    d = np.array([[0.0, 2.0], [2.0, 0.0]])
    assert solve_tour(d).length == 2.0
    assert solve_tour(d, closed=True).length == 4.0
    assert solve_tour(d, start=1).order.tolist() == [1, 0]
    assert solve_tour(d, end=1).order.tolist() == [0, 1]
    assert solve_tour(d, closed=True, start=1).order.tolist() == [1, 0]


@pytest.mark.parametrize("n", [5, 12, 13, 40, 90])
@pytest.mark.parametrize(
    ("closed", "start", "end"),
    [(True, 3, None), (False, None, None), (False, 2, 4), (False, None, 1)],
)
def test_tour_invariants(n, closed, start, end):
    pts = _points(n, n)
    t = tour_of_points(pts, start=start, end=end, closed=closed, seed=1)
    assert isinstance(t, Tour)
    assert t.order.dtype == np.int64
    assert sorted(t.order.tolist()) == list(range(n))
    if start is not None:
        assert t.order[0] == start
    if end is not None:
        assert t.order[-1] == end
    d = np.linalg.norm(pts[:, None] - pts[None, :], axis=2)
    assert t.length == pytest.approx(tour_length(d, t.order, closed=closed), rel=1e-12)
    assert t.proved_optimal == (n <= EXACT_MAX_NODES)


def test_same_seed_same_tour_and_effort_zero_is_local_optimum_only():
    pts = _points(70, 5)
    a = tour_of_points(pts, seed=7)
    b = tour_of_points(pts, seed=7)
    assert np.array_equal(a.order, b.order) and a.length == b.length
    plain = tour_of_points(pts, seed=7, effort=0)
    assert a.length <= plain.length


def test_points_on_a_line_heuristic_finds_the_sweep():
    x = np.random.default_rng(2).permutation(40).astype(float)
    pts = np.stack([x, np.zeros(40), np.zeros(40)], axis=1)
    free = tour_of_points(pts)
    assert free.length == pytest.approx(39.0)
    left = int(np.argmin(x))
    right = int(np.argmax(x))
    fixed = tour_of_points(pts, start=right, end=left)
    assert fixed.length == pytest.approx(39.0)
    assert tour_of_points(pts, closed=True).length == pytest.approx(78.0)


def test_large_penalty_edges_are_avoided():
    pts = _points(30, 9)
    d = np.linalg.norm(pts[:, None] - pts[None, :], axis=2)
    base = solve_tour(d)
    used = list(zip(base.order[:-1].tolist(), base.order[1:].tolist(), strict=True))
    penal = d.copy()
    for i, j in used[:5]:
        penal[i, j] = penal[j, i] = 1e9
    t = solve_tour(penal)
    assert t.length < 1e9
    edges = {frozenset(e) for e in zip(t.order[:-1].tolist(), t.order[1:].tolist(), strict=True)}
    assert not edges & {frozenset(e) for e in used[:5]}


def test_diagonal_is_ignored():
    pts = _points(8, 4)
    d = np.linalg.norm(pts[:, None] - pts[None, :], axis=2)
    noisy = d + np.diag(np.full(8, 5.0))
    assert solve_tour(noisy, closed=True).length == pytest.approx(solve_tour(d, closed=True).length)
