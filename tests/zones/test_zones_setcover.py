"""Set cover helpers against brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.sparse import csr_matrix

from orchard.zones.setcover import bool_csr, exact_cover, greedy_cover, lp_bound, round_cover


def _brute(mat: np.ndarray) -> int:
    m = mat.shape[0]
    for size in range(1, m + 1):
        for rows in itertools.combinations(range(m), size):
            if mat[list(rows)].any(axis=0).all():
                return size
    raise AssertionError("infeasible")


@pytest.mark.parametrize("seed", range(12))
def test_exact_cover_matches_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    dense = rng.uniform(size=(10, 12)) < 0.3
    dense[rng.integers(10, size=12), np.arange(12)] = True  # every column coverable
    mat = csr_matrix(dense.astype(np.float64))
    bound = lp_bound(mat)
    best = _brute(dense)
    assert bound.value <= best + 1e-9
    greedy = greedy_cover(mat)
    rounded = round_cover(mat, bound.x)
    for rows in (greedy, rounded):
        assert dense[rows].any(axis=0).all()
    inc = greedy if len(greedy) <= len(rounded) else rounded
    sol = exact_cover(mat, len(inc), bound, max_ilp_sets=1000)
    assert sol.optimal
    if sol.rows is None:
        assert len(inc) == best
    else:
        assert dense[sol.rows].any(axis=0).all() and len(sol.rows) == best


def test_lp_bound_certified_on_triangle() -> None:
    # three sets, each pair of three elements: LP optimum 1.5, ILP 2
    mat = csr_matrix(np.array([[1, 1, 0], [0, 1, 1], [1, 0, 1]], dtype=np.float64))
    bound = lp_bound(mat)
    assert bound.value == pytest.approx(1.5)
    assert np.all(bound.reduced_cost >= -1e-12)
    sol = exact_cover(mat, 3, bound, max_ilp_sets=10)
    assert sol.optimal and sol.rows is not None and len(sol.rows) == 2
    proof = exact_cover(mat, 2, bound, max_ilp_sets=10)
    assert proof.optimal and proof.rows is None and not proof.ilp_ran  # LP: ceil(1.5) = 2


@pytest.mark.parametrize("seed", range(6))
def test_fast_lp_agrees_with_linprog(seed: int) -> None:
    # the fast path (highspy, dual simplex) and linprog's HiGHS: the same LP optimum, and
    # each certified bound is a dual-feasible sum (never above the optimum)
    rng = np.random.default_rng(seed)
    dense = rng.random((int(rng.integers(20, 400)), int(rng.integers(5, 60)))) < 0.15
    dense[rng.integers(0, len(dense), dense.shape[1]), np.arange(dense.shape[1])] = True
    mat = csr_matrix(dense.astype(np.float64))
    slow, fast = lp_bound(mat), lp_bound(mat, fast=True)
    assert fast.value == pytest.approx(slow.value, abs=1e-7)
    for bound in (slow, fast):
        assert np.all(mat.T @ bound.x >= 1 - 1e-7) and bound.x.sum() == pytest.approx(bound.value)
        assert np.all(bound.reduced_cost >= -1e-12) and np.all(bound.y >= 0)


@pytest.mark.parametrize("shape", [(0, 5), (4, 0), (1, 1), (37, 11), (300, 120)])
def test_bool_csr_is_the_float_csr_of_the_sets(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(sum(shape))
    sets = rng.random(shape) < 0.3
    fast, plain = bool_csr(sets), csr_matrix(sets.astype(np.float64))
    assert fast.shape == plain.shape and fast.has_sorted_indices
    assert np.array_equal(fast.indptr, plain.indptr) and np.array_equal(fast.indices, plain.indices)
    assert np.array_equal(fast.data, plain.data)


@pytest.mark.parametrize("seed", range(6))
def test_greedy_takes_the_set_covering_most_uncovered_apples(seed: int) -> None:
    """``greedy_cover`` agrees with greedy done by hand on the dense matrix: the set with
    most apples still uncovered, the lowest row on ties, then sets made redundant by
    later ones dropped (last chosen first)."""
    rng = np.random.default_rng(seed)
    sets = rng.random((rng.integers(20, 200), rng.integers(5, 60))) < rng.uniform(0.05, 0.4)
    sets[rng.integers(0, len(sets), sets.shape[1]), np.arange(sets.shape[1])] = True
    uncovered = np.ones(sets.shape[1], dtype=bool)
    chosen: list[int] = []
    while uncovered.any():
        r = int(np.argmax((sets & uncovered).sum(axis=1)))
        chosen.append(r)
        uncovered &= ~sets[r]
    count = sets[chosen].sum(axis=0)
    kept = list(chosen)
    for r in reversed(chosen):
        if np.all(count[sets[r]] > 1):
            count[sets[r]] -= 1
            kept.remove(r)
    assert greedy_cover(bool_csr(sets)).tolist() == sorted(kept)
