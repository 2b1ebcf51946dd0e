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
    cov: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    col_ptr: np.ndarray,
    col_rows: np.ndarray,
    start: np.ndarray,
    swaps: int,
    draws: np.ndarray,
) -> tuple[bool, np.ndarray]:
    """A cover with ``len(start)`` sets found from ``start`` within ``swaps`` (compiled).
    The sets come as the bool matrix ``cov``, as CSR (``indptr``/``indices``: the apples
    of each set, ascending) and as CSC (``col_ptr``/``col_rows``: the sets of each apple,
    ascending), so a step costs the sizes of the sets it touches, not the matrix's.
    ``draws`` (``swaps`` uniform numbers in [0, 1)) pick the uncovered apple of each
    swap. Returns (found, rows)."""
    n = len(col_ptr) - 1
    t = len(start)
    weight = np.ones(n)
    chosen = start.copy()
    count = np.zeros(n, dtype=np.int64)
    n_unc = n
    for c in chosen:
        for p in range(indptr[c], indptr[c + 1]):
            j = indices[p]
            if count[j] == 0:
                n_unc -= 1
            count[j] += 1
    uncovered = np.empty(n, dtype=np.int64)
    last_added = -1
    for step in range(swaps):
        if n_unc == 0:
            return True, chosen
        # remove the chosen set of least loss (not the one added last)
        best_k, best_loss = -1, np.inf
        for k in range(t):
            c = chosen[k]
            if c == last_added and t > 1:
                continue
            loss = 0.0
            for p in range(indptr[c], indptr[c + 1]):
                j = indices[p]
                if count[j] == 1:
                    loss += weight[j]
            if loss < best_loss:
                best_k, best_loss = k, loss
        out = chosen[best_k]
        for p in range(indptr[out], indptr[out + 1]):
            j = indices[p]
            count[j] -= 1
            if count[j] == 0:
                n_unc += 1
        q = 0
        for j in range(n):
            if count[j] == 0:
                uncovered[q] = j
                q += 1
        pick = uncovered[min(int(draws[step] * n_unc), n_unc - 1)]
        n_rows = col_ptr[pick + 1] - col_ptr[pick]
        # add the set covering ``pick`` with the most uncovered weight
        add, best_gain = -1, -1.0
        for p in range(col_ptr[pick], col_ptr[pick + 1]):
            r = col_rows[p]
            if r == out and n_rows > 1:
                continue
            gain = 0.0
            for qq in range(n_unc):
                if cov[r, uncovered[qq]]:
                    gain += weight[uncovered[qq]]
            if gain > best_gain:
                add, best_gain = r, gain
        chosen[best_k] = add
        for p in range(indptr[add], indptr[add + 1]):
            j = indices[p]
            if count[j] == 0:
                n_unc -= 1
            count[j] += 1
        last_added = add
        for j in range(n):
            if count[j] == 0:
                weight[j] += 1.0
    return n_unc == 0, chosen


def _sparse(cov: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """CSR and CSC index arrays of the bool matrix ``cov`` (indices ascending)."""
    m = np.asarray(cov, dtype=np.bool_)
    rows, cols = np.nonzero(m)
    indptr = np.r_[0, np.cumsum(m.sum(axis=1))].astype(np.int64)
    order = np.lexsort((rows, cols))
    col_ptr = np.r_[0, np.cumsum(m.sum(axis=0))].astype(np.int64)
    return indptr, cols.astype(np.int64), col_ptr, rows[order].astype(np.int64)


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
    dense = np.ascontiguousarray(cov, dtype=np.bool_)
    sparse = _sparse(dense)
    while len(best) - 1 >= max(floor, 1):
        counts = cov[best].sum(axis=0)
        loss = [int((cov[c] & (counts == 1)).sum()) for c in best]
        start = [c for k, c in enumerate(best) if k != int(np.argmin(loss))]
        ok, rows = _search(
            dense,
            *sparse,
            np.asarray(start, dtype=np.int64),
            int(swaps),
            rng.random(int(swaps)),
        )
        if not ok:
            break
        best = sorted(int(r) for r in rows)
    return np.asarray(best, dtype=np.int64)
