"""lazy_tour with hand-made real costs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchard.errors import PlanningError
from orchard.tours import lazy_tour, solve_tour


def _grid(n: int, seed: int) -> np.ndarray:
    pts = np.random.default_rng(seed).random((n, 3)) * [5.0, 1.0, 4.0]
    return np.linalg.norm(pts[:, None] - pts[None, :], axis=2)


def _edges(order: np.ndarray, closed: bool) -> set[tuple[int, int]]:
    seq = order.tolist()
    pairs = list(zip(seq[:-1], seq[1:], strict=True)) + ([(seq[-1], seq[0])] if closed else [])
    return {(min(a, b), max(a, b)) for a, b in pairs}


class Counter:
    def __init__(self, straight: np.ndarray, expensive: dict[tuple[int, int], float]):
        self.straight = straight
        self.expensive = expensive
        self.calls: list[tuple[int, int]] = []

    def __call__(self, i: int, j: int) -> float:
        assert i < j
        self.calls.append((i, j))
        return self.expensive.get((i, j), float(self.straight[i, j]))


@pytest.mark.parametrize(("n", "closed"), [(9, True), (9, False), (30, True), (30, False)])
def test_expensive_edge_is_avoided_and_few_pairs_are_checked(n, closed):
    straight = _grid(n, n)
    plain = solve_tour(straight, closed=closed)
    blocked = sorted(_edges(plain.order, closed))[0]
    real = Counter(straight, {blocked: 100.0})
    res = lazy_tour(straight, real, closed=closed)
    used = _edges(res.tour.order, closed)
    assert blocked not in used
    assert blocked in res.checked
    assert used <= res.checked
    assert len(real.calls) == len(set(real.calls)) == len(res.checked)
    assert len(res.checked) < n * (n - 1) // 2
    assert res.rounds >= 2
    assert res.dist[blocked] == 100.0 == res.dist[blocked[::-1]]
    assert res.tour.length == pytest.approx(
        sum(res.dist[i, j] for i, j in zip(res.tour.order[:-1], res.tour.order[1:], strict=True))
        + (res.dist[res.tour.order[-1], res.tour.order[0]] if closed else 0.0)
    )
    # Exactness carries over: n = 9 is solved by Held-Karp on bounds, so the lazy tour is
    # as short as the exact tour on the fully evaluated matrix.
    if n <= 12:
        assert res.tour.proved_optimal
        full = straight.copy()
        full[blocked] = full[blocked[::-1]] = 100.0
        assert res.tour.length == pytest.approx(solve_tour(full, closed=closed).length)


def test_infeasible_edges_are_avoided():
    straight = _grid(10, 1)
    plain = solve_tour(straight, start=0)
    bad = sorted(_edges(plain.order, False))[:2]
    real = Counter(straight, dict.fromkeys(bad, math.inf))
    res = lazy_tour(straight, real, start=0)
    assert not _edges(res.tour.order, False) & set(bad)
    assert res.infeasible == frozenset(bad)
    assert res.tour.order[0] == 0
    assert np.isfinite(res.dist).all()


def test_no_feasible_tour_raises_planning_error_naming_the_edge():
    straight = _grid(4, 2)

    def real(i: int, j: int) -> float:
        return math.inf if 3 in (i, j) else float(straight[i, j])

    with pytest.raises(PlanningError, match=r"infeasible edge \(\d, 3\)"):
        lazy_tour(straight, real, closed=True)


def test_single_node_needs_no_evaluation():
    res = lazy_tour(np.zeros((1, 1)), lambda i, j: 1.0)
    assert res.tour.order.tolist() == [0] and res.checked == frozenset() and res.rounds == 1
