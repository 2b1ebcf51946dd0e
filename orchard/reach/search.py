"""Shrinking a set cover by local search (weighted two-stage exchange).

Given a cover of ``k`` candidate sets, look for one of ``k - 1``: drop the set whose
loss (the weight of the apples only it covers) is smallest, then repeatedly swap:
remove the chosen set of least loss, add the set that covers the most weight of the
uncovered apples among the sets covering one uncovered apple, and raise the weight of
every apple still uncovered (so the search leaves local minima; after Gao et al.,
"An efficient local search heuristic with row weighting for the unicost set covering
problem", EJOR 2015). The budget is a number of swaps, and ties break by row index
and draws from a seeded generator, so the result is deterministic. The swaps run
compiled (numba).
"""

from __future__ import annotations

import numba
import numpy as np

SWAPS_PER_ZONE = 300  # swap budget of one attempt, per zone of the cover it starts from


@numba.njit(cache=True, nogil=True)
def _search(
    cov: np.ndarray, start: np.ndarray, swaps: int, draws: np.ndarray
) -> tuple[bool, np.ndarray]:
    """A cover with ``len(start)`` sets found from ``start`` within ``swaps`` (compiled).
    ``draws`` (``swaps`` uniform numbers in [0, 1)) pick the uncovered apple of each
    swap. Returns (found, rows)."""
    m, n = cov.shape
    t = len(start)
    weight = np.ones(n)
    chosen = start.copy()
    count = np.zeros(n, dtype=np.int64)
    for c in chosen:
        for j in range(n):
            if cov[c, j]:
                count[j] += 1
    uncovered = np.empty(n, dtype=np.int64)
    last_added = -1
    for step in range(swaps):
        n_unc = 0
        for j in range(n):
            if count[j] == 0:
                n_unc += 1
        if n_unc == 0:
            return True, chosen
        # remove the chosen set of least loss (not the one added last)
        best_k, best_loss = -1, np.inf
        for k in range(t):
            c = chosen[k]
            if c == last_added and t > 1:
                continue
            loss = 0.0
            for j in range(n):
                if cov[c, j] and count[j] == 1:
                    loss += weight[j]
            if loss < best_loss:
                best_k, best_loss = k, loss
        out = chosen[best_k]
        for j in range(n):
            if cov[out, j]:
                count[j] -= 1
        n_unc = 0
        for j in range(n):
            if count[j] == 0:
                uncovered[n_unc] = j
                n_unc += 1
        pick = uncovered[min(int(draws[step] * n_unc), n_unc - 1)]
        n_rows = 0
        for r in range(m):
            if cov[r, pick]:
                n_rows += 1
        # add the set covering ``pick`` with the most uncovered weight
        add, best_gain = -1, -1.0
        for r in range(m):
            if not cov[r, pick] or (r == out and n_rows > 1):
                continue
            gain = 0.0
            for q in range(n_unc):
                if cov[r, uncovered[q]]:
                    gain += weight[uncovered[q]]
            if gain > best_gain:
                add, best_gain = r, gain
        chosen[best_k] = add
        for j in range(n):
            if cov[add, j]:
                count[j] += 1
        last_added = add
        for j in range(n):
            if count[j] == 0:
                weight[j] += 1.0
    for j in range(n):
        if count[j] == 0:
            return False, chosen
    return True, chosen


def shrink_cover(
    cov: np.ndarray, cover: np.ndarray, floor: int, seed: int, swaps: int | None = None
) -> np.ndarray:
    """The smallest cover found from ``cover`` (rows of the bool matrix ``cov``), never
    below ``floor`` (a lower bound: no search below it). ``swaps``: budget of each
    attempt (default ``SWAPS_PER_ZONE`` per zone of ``cover``: larger covers have more
    ways to rearrange)."""
    swaps = SWAPS_PER_ZONE * len(cover) if swaps is None else swaps
    best = sorted(int(r) for r in cover)
    rng = np.random.default_rng(seed)
    while len(best) - 1 >= max(floor, 1):
        counts = cov[best].sum(axis=0)
        loss = [int((cov[c] & (counts == 1)).sum()) for c in best]
        start = [c for k, c in enumerate(best) if k != int(np.argmin(loss))]
        ok, rows = _search(
            np.ascontiguousarray(cov, dtype=np.bool_),
            np.asarray(start, dtype=np.int64),
            int(swaps),
            rng.random(int(swaps)),
        )
        if not ok:
            break
        best = sorted(int(r) for r in rows)
    return np.asarray(best, dtype=np.int64)
