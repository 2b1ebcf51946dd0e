"""Set-cover pieces of the reach-aware zoning on hand-solved instances."""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix

from orchard.reach.search import shrink_cover
from orchard.zones.setcover import greedy_cover, lp_bound, lp_bound_generated


def test_shrink_cover_beats_greedy_on_the_classic_trap() -> None:
    # greedy takes the 7-apple set C first, then D and A: 3 sets; the optimum is A + B
    cov = np.zeros((4, 12), dtype=bool)
    cov[0, [0, 1, 2, 3, 4, 5]] = True  # A
    cov[1, [6, 7, 8, 9, 10, 11]] = True  # B
    cov[2, [0, 1, 2, 6, 7, 8, 9]] = True  # C
    cov[3, [3, 4, 10, 11]] = True  # D
    greedy = greedy_cover(csr_matrix(cov.astype(float)))
    assert len(greedy) == 3
    best = shrink_cover(cov, greedy, floor=1, seed=0)
    assert best.tolist() == [0, 1]
    assert shrink_cover(cov, greedy, floor=1, seed=0).tolist() == best.tolist()  # repeatable


def test_shrink_cover_stops_at_the_floor() -> None:
    cov = np.eye(4, dtype=bool)
    assert shrink_cover(cov, np.arange(4), floor=4, seed=3).tolist() == [0, 1, 2, 3]


def test_row_generation_gives_the_full_lp_value() -> None:
    rng = np.random.default_rng(1)
    cov = rng.random((400, 60)) < 0.08
    cov[np.arange(60) % 400, np.arange(60)] = True
    mat = csr_matrix(cov.astype(float))
    full = lp_bound(mat)
    gen = lp_bound_generated(mat, greedy_cover(mat), rounds=50, batch=20)
    assert abs(full.value - gen.value) < 1e-6
    early = lp_bound_generated(mat, greedy_cover(mat), rounds=0)
    assert early.value <= full.value + 1e-9  # certified even when stopped early
