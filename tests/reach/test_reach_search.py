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


def _reference_search(
    cov: np.ndarray, start: np.ndarray, swaps: int, draws: np.ndarray
) -> tuple[bool, list[int]]:
    """The swap rule of ``orchard.reach.search`` written plainly, apple by apple."""
    m, n = cov.shape
    weight = np.ones(n)
    chosen = [int(c) for c in start]
    count = cov[chosen].sum(axis=0).astype(int)
    last_added = -1
    for step in range(swaps):
        if (count == 0).sum() == 0:
            return True, chosen
        losses = [
            np.inf if (c == last_added and len(chosen) > 1) else weight[cov[c] & (count == 1)].sum()
            for c in chosen
        ]
        k = int(np.argmin(losses))
        out = chosen[k]
        count -= cov[out]
        uncovered = np.flatnonzero(count == 0)
        pick = uncovered[min(int(draws[step] * len(uncovered)), len(uncovered) - 1)]
        rows = np.flatnonzero(cov[:, pick])
        gains = [
            -np.inf if (r == out and len(rows) > 1) else weight[uncovered[cov[r, uncovered]]].sum()
            for r in rows
        ]
        add = int(rows[int(np.argmax(gains))])
        chosen[k] = add
        count += cov[add]
        last_added = add
        weight[count == 0] += 1.0
    return bool((count == 0).sum() == 0), chosen


def test_compiled_swaps_agree_with_the_plain_rule() -> None:
    from orchard.reach.search import _search, _sparse
    from orchard.reach.setops import packed_rows

    rng = np.random.default_rng(7)
    for trial in range(12):
        m, n = int(rng.integers(20, 90)), int(rng.integers(30, 200))  # 1 to 4 bit words
        cov = rng.random((m, n)) < rng.uniform(0.08, 0.3)
        cov[rng.integers(m, size=n), np.arange(n)] = True  # every apple coverable
        cover = greedy_cover(csr_matrix(cov.astype(float)))
        start = np.asarray(cover[1:], dtype=np.int64)  # one set short: swaps must repair
        swaps = 60
        draws = rng.random(swaps)
        found, rows = _search(packed_rows(cov), *_sparse(cov), start, swaps, draws)
        want_found, want_rows = _reference_search(cov, start, swaps, draws)
        assert found == want_found, trial
        assert rows.tolist() == want_rows, trial


def test_lowest_bit_of_every_word() -> None:
    from orchard.reach.search import _lowest

    for i in range(64):
        below = (1 << i) - 1  # bits under i, cleared by the x & -x step
        assert _lowest(np.uint64((1 << i) | (~below & ((1 << 64) - 1)))) == i
