"""The compiled iterated 3-opt: agreement with Held-Karp, consistent move gains."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.tours import tour_length
from orchard.tours._kernels import apply_move, best_move
from orchard.tours.exact import held_karp_order
from orchard.tours.heuristic import DEEP_NEIGHBOURS, heuristic_order, neighbour_lists

MODES = [
    (True, None, None),
    (True, 4, None),
    (False, None, None),
    (False, 3, None),
    (False, None, 5),
    (False, 0, 7),
]


def _matrix(n: int, seed: int) -> np.ndarray:
    pts = np.random.default_rng(seed).random((n, 3))
    return np.linalg.norm(pts[:, None] - pts[None, :], axis=2)


@pytest.mark.parametrize(("closed", "start", "end"), MODES)
def test_heuristic_agrees_with_held_karp(closed, start, end):
    gaps = []
    for seed in range(8):
        n = 8 + seed % 5  # 8..12
        d = _matrix(n, 100 + seed)
        exact = tour_length(
            d, held_karp_order(d, start=start, end=end, closed=closed), closed=closed
        )
        order = heuristic_order(d, start=start, end=end, closed=closed, seed=seed, effort=60)
        assert sorted(order.tolist()) == list(range(n))
        if closed:
            assert order[0] == (0 if start is None else start)
        else:
            assert start is None or order[0] == start
            assert end is None or order[-1] == end
        length = tour_length(d, order, closed=closed)
        assert length >= exact * (1 - 1e-12)
        gaps.append(length / exact - 1)
    assert max(gaps) < 0.02
    assert sum(g < 1e-9 for g in gaps) >= 7  # optimal on (nearly) all of them


def _length(d: np.ndarray, tour: np.ndarray) -> float:
    return float(d[tour, np.roll(tour, -1)].sum())


def test_each_move_gains_exactly_what_it_claims():
    rng = np.random.default_rng(0)
    for trial in range(15):
        m = int(rng.integers(6, 40))
        d = _matrix(m, trial)
        dummy = m - 1 if trial % 3 else -1
        fixed = np.zeros((m, m), dtype=bool)
        if trial % 3 == 2:
            fixed[m - 1, 0] = fixed[0, m - 1] = True
        if dummy >= 0:
            d[dummy, :] = d[:, dummy] = 0.0
        near, near_len = neighbour_lists(d, dummy)
        middle = rng.permutation(m - 2) + 1
        tour = np.array([m - 1, 0, *middle], dtype=np.int64)  # holds the fixed edge
        pos = np.argsort(tour)
        mv = np.empty(8, dtype=np.int64)
        for _ in range(200):
            best_gain, best = 0.0, None
            for v in range(m):
                gain = best_move(
                    d, tour, pos, near, near_len, DEEP_NEIGHBOURS, fixed, bool(fixed.any()), v, mv
                )
                if mv[0] >= 0 and gain > best_gain:
                    best_gain, best = gain, mv.copy()
            if best is None:
                break
            before = _length(d, tour)
            apply_move(tour, pos, best)
            assert sorted(tour.tolist()) == list(range(m))
            assert np.array_equal(pos[tour], np.arange(m))
            assert before - _length(d, tour) == pytest.approx(best_gain, abs=1e-9)
            if fixed.any():
                p = pos[0]
                assert m - 1 in (tour[(p + 1) % m], tour[p - 1])
