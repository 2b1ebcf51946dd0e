"""The iterated 3-opt search: agreement with Held-Karp, consistent move gains."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.tours import tour_length
from orchard.tours.exact import held_karp_order
from orchard.tours.heuristic import heuristic_order
from orchard.tours.local_search import CycleSearch, neighbour_lists
from orchard.tours.three_opt import apply_three_opt, best_three_opt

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


def test_each_move_gains_exactly_what_it_claims():
    rng = np.random.default_rng(0)
    for trial in range(15):
        m = int(rng.integers(6, 40))
        d = _matrix(m, trial)
        dummy = m - 1 if trial % 3 else None
        fixed = {(m - 1, 0)} if trial % 3 == 2 else set()
        if dummy is not None:
            d[dummy, :] = d[:, dummy] = 0.0
        search = CycleSearch(d, neighbour_lists(d, dummy), fixed, dummy)
        middle = (rng.permutation(m - 2) + 1).tolist()
        search.set_tour([m - 1, 0, *middle])  # contains the fixed edge (m - 1, 0)
        for _ in range(200):
            moves = [(best_three_opt(search, v), v) for v in range(m)]
            (gain, move), _ = max(moves, key=lambda mv: mv[0][0])
            if move is None:
                break
            before = search.length()
            apply_three_opt(search, move)
            assert sorted(search.tour) == list(range(m))
            assert before - search.length() == pytest.approx(gain, abs=1e-9)
            for a, b in fixed:
                assert search.succ(a) == b or search.pred(a) == b
