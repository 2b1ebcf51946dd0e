"""Held-Karp against brute force on every tour mode."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from orchard.tours import tour_length
from orchard.tours.exact import EXACT_MAX_NODES, held_karp_order

MODES = [
    # (closed, start, end)
    (True, None, None),
    (True, 2, None),
    (False, None, None),
    (False, 1, None),
    (False, None, 2),
    (False, 0, 2),
]


def _matrix(n: int, seed: int) -> np.ndarray:
    pts = np.random.default_rng(seed).random((n, 3))
    return np.linalg.norm(pts[:, None] - pts[None, :], axis=2)


def _brute(d: np.ndarray, closed: bool, start: int | None, end: int | None) -> float:
    n = d.shape[0]
    best = np.inf
    for perm in itertools.permutations(range(n)):
        if closed and perm[0] != (0 if start is None else start):
            continue
        if not closed and start is not None and perm[0] != start:
            continue
        if not closed and end is not None and perm[-1] != end:
            continue
        best = min(best, tour_length(d, np.array(perm), closed=closed))
    return best


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8])
@pytest.mark.parametrize(("closed", "start", "end"), MODES)
def test_held_karp_matches_brute_force(n: int, closed: bool, start: int | None, end: int | None):
    for seed in range(2):
        d = _matrix(n, seed + 10 * n)
        order = held_karp_order(d, start=start, end=end, closed=closed)
        assert sorted(order.tolist()) == list(range(n))
        assert order.dtype == np.int64
        if closed:
            assert order[0] == (0 if start is None else start)
        else:
            if start is not None:
                assert order[0] == start
            if end is not None:
                assert order[-1] == end
        assert tour_length(d, order, closed=closed) == pytest.approx(
            _brute(d, closed, start, end), rel=1e-12
        )


def test_held_karp_on_a_line_is_sorted_order():
    x = np.array([3.0, 0.0, 7.0, 1.0, 4.0, 9.0, 2.0, 8.0, 5.0, 6.0, 10.0, 11.0])
    d = np.abs(x[:, None] - x[None, :])
    order = held_karp_order(d, start=None, end=None, closed=False)
    assert tour_length(d, order, closed=False) == pytest.approx(11.0)
    assert x[order].tolist() in (sorted(x.tolist()), sorted(x.tolist())[::-1])
    closed = held_karp_order(d, start=None, end=None, closed=True)
    assert tour_length(d, closed, closed=True) == pytest.approx(22.0)


def test_held_karp_handles_the_size_limit_and_refuses_more():
    d = _matrix(EXACT_MAX_NODES, 3)
    order = held_karp_order(d, start=None, end=None, closed=False)
    assert sorted(order.tolist()) == list(range(EXACT_MAX_NODES))
    with pytest.raises(Exception, match="at most"):
        held_karp_order(_matrix(EXACT_MAX_NODES + 1, 3), start=None, end=None, closed=False)
