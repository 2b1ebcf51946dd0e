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

from orchard.reach.setops import packed_rows

SWAPS_PER_ZONE = 300  # swap budget of one attempt, per zone of the cover it starts from


_ONE = np.uint64(1)
_DEBRUIJN = 0x03F79D71B4CB0A89  # a de Bruijn sequence: x * it >> 58 differs for each bit x


def _bit_index_table() -> np.ndarray:
    """``table[(2**i * _DEBRUIJN mod 2**64) >> 58] == i`` for the 64 bits ``i``."""
    table = np.zeros(64, dtype=np.int64)
    for i in range(64):
        table[((1 << i) * _DEBRUIJN % (1 << 64)) >> 58] = i
    return table


_BIT_INDEX = _bit_index_table()


@numba.njit(cache=True, nogil=True)
def _lowest(x: np.uint64) -> int:
    """Index of the lowest set bit of ``x`` (nonzero)."""
    return _BIT_INDEX[((x & (~x + _ONE)) * np.uint64(_DEBRUIJN)) >> np.uint64(58)]


@numba.njit(cache=True, nogil=True)
def _flip(words: np.ndarray, j: int) -> None:
    """Toggle bit ``j`` of the bit set ``words``."""
    words[j >> 6] ^= _ONE << np.uint64(j & 63)


@numba.njit(cache=True, nogil=True)
def _weight_in(row: np.ndarray, other: np.ndarray, weight: np.ndarray) -> float:
    """Sum of ``weight`` over the apples in both bit sets."""
    s = 0.0
    for q in range(row.shape[0]):
        x = row[q] & other[q]
        while x:
            s += weight[(q << 6) + _lowest(x)]
            x &= x - _ONE
    return s


@numba.njit(cache=True, nogil=True)
def _nth_member(words: np.ndarray, rank: int) -> int:
    """The member of rank ``rank`` (0 = smallest) of the bit set ``words``."""
    seen = 0
    for q in range(words.shape[0]):
        x = words[q]
        y = x
        cnt = 0
        while y:
            cnt += 1
            y &= y - _ONE
        if seen + cnt > rank:
            for _ in range(rank - seen):
                x &= x - _ONE
            return (q << 6) + _lowest(x)
        seen += cnt
    return -1


@numba.njit(cache=True, nogil=True)
def _search(
    bits: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    col_ptr: np.ndarray,
    col_rows: np.ndarray,
    start: np.ndarray,
    swaps: int,
    draws: np.ndarray,
) -> tuple[bool, np.ndarray]:
    """A cover with ``len(start)`` sets found from ``start`` within ``swaps`` (compiled).
    The sets come as bit rows ``bits`` (:func:`~orchard.reach.setops.packed_rows`), as
    CSR (``indptr``/
    ``indices``: the apples of each set, ascending) and as CSC (``col_ptr``/``col_rows``:
    the sets of each apple, ascending). The apples covered by no chosen set and by
    exactly one are kept as bit sets, so a step costs a few word operations per set it
    weighs, not the apples' count. ``draws`` (``swaps`` uniform numbers in [0, 1)) pick
    the uncovered apple of each swap. Returns (found, rows)."""
    n = len(col_ptr) - 1
    w = bits.shape[1]
    t = len(start)
    weight = np.ones(n)  # whole numbers: their sums are exact in any order
    chosen = start.copy()
    count = np.zeros(n, dtype=np.int64)
    uncovered = np.zeros(w, dtype=np.uint64)  # count == 0
    single = np.zeros(w, dtype=np.uint64)  # count == 1
    for c in chosen:
        for p in range(indptr[c], indptr[c + 1]):
            count[indices[p]] += 1
    n_unc = 0
    for j in range(n):
        if count[j] == 0:
            _flip(uncovered, j)
            n_unc += 1
        elif count[j] == 1:
            _flip(single, j)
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
            loss = _weight_in(bits[c], single, weight)
            if loss < best_loss:
                best_k, best_loss = k, loss
        out = chosen[best_k]
        for p in range(indptr[out], indptr[out + 1]):
            j = indices[p]
            count[j] -= 1
            if count[j] == 0:
                n_unc += 1
                _flip(single, j)
                _flip(uncovered, j)
            elif count[j] == 1:
                _flip(single, j)
        pick = _nth_member(uncovered, min(int(draws[step] * n_unc), n_unc - 1))
        n_rows = col_ptr[pick + 1] - col_ptr[pick]
        # add the set covering ``pick`` with the most uncovered weight
        add, best_gain = -1, -1.0
        for p in range(col_ptr[pick], col_ptr[pick + 1]):
            r = col_rows[p]
            if r == out and n_rows > 1:
                continue
            gain = _weight_in(bits[r], uncovered, weight)
            if gain > best_gain:
                add, best_gain = r, gain
        chosen[best_k] = add
        for p in range(indptr[add], indptr[add + 1]):
            j = indices[p]
            if count[j] == 0:
                n_unc -= 1
                _flip(uncovered, j)
                _flip(single, j)
            elif count[j] == 1:
                _flip(single, j)
            count[j] += 1
        last_added = add
        for q in range(w):
            x = uncovered[q]
            while x:
                weight[(q << 6) + _lowest(x)] += 1.0
                x &= x - _ONE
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
    bits = packed_rows(dense)
    while len(best) - 1 >= max(floor, 1):
        counts = cov[best].sum(axis=0)
        loss = [int((cov[c] & (counts == 1)).sum()) for c in best]
        start = [c for k, c in enumerate(best) if k != int(np.argmin(loss))]
        ok, rows = _search(
            bits,
            *sparse,
            np.asarray(start, dtype=np.int64),
            int(swaps),
            rng.random(int(swaps)),
        )
        if not ok:
            break
        best = sorted(int(r) for r in rows)
    return np.asarray(best, dtype=np.int64)
