"""Reductions of a coverage matrix that change no minimum cover: duplicate candidate
sets, and sets contained in a nearby candidate's set.

Neither kind of set is ever needed by a minimum cover (nor by the LP): a duplicate
can be replaced by its first occurrence, a contained set by the set containing it.
Rows are bit-packed into 64-bit words, so comparing two sets costs a few word
operations (compiled with numba).
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.spatial import cKDTree


def packed_rows(cov: np.ndarray) -> np.ndarray:
    """``(m, w)`` uint64, ``w >= 1``: row ``i`` of the bool matrix ``cov`` as a bit set,
    column ``j`` at bit ``j % 64`` of word ``j // 64`` (the cover search reads bits by
    column)."""
    packed = np.packbits(np.asarray(cov, dtype=bool), axis=1, bitorder="little")
    pad = (-packed.shape[1]) % 8 or (8 if packed.shape[1] == 0 else 0)
    if pad:
        packed = np.pad(packed, ((0, 0), (0, pad)))
    return np.ascontiguousarray(np.ascontiguousarray(packed).view("<u8"), dtype=np.uint64)


def unique_rows(cov: np.ndarray, packed: np.ndarray | None = None) -> np.ndarray:
    """Indices of the first occurrence of each distinct row of ``cov``, ascending
    (``packed``: its rows as :func:`packed_rows` gives them, when the caller has them)."""
    if len(cov) == 0:
        return np.zeros(0, dtype=np.int64)
    packed = packed_rows(cov) if packed is None else packed
    rows = packed.view(np.dtype((np.void, packed.shape[1] * 8))).ravel()
    _, first = np.unique(rows, return_index=True)
    return np.sort(first).astype(np.int64)


@numba.njit(cache=True, nogil=True)
def _contained(words: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Per row: contained in the other row of some pair (rows distinct)."""
    out = np.zeros(words.shape[0], dtype=np.bool_)
    w = words.shape[1]
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        i_in_j = True
        j_in_i = True
        for k in range(w):
            a, b = words[i, k], words[j, k]
            if a & ~b:
                i_in_j = False
            if b & ~a:
                j_in_i = False
            if not (i_in_j or j_in_i):
                break
        if i_in_j:
            out[i] = True
        if j_in_i:
            out[j] = True
    return out


def drop_near_dominated(
    cands: np.ndarray, sub: np.ndarray, radius_m: float, packed: np.ndarray | None = None
) -> np.ndarray:
    """Indices of the rows of ``sub`` (distinct sets) not strictly contained in the set of
    a candidate within ``radius_m`` (neighbours cover nearly the same apples), ascending
    (``packed``: the rows as :func:`packed_rows` gives them, when the caller has them)."""
    if len(sub) < 2:
        return np.arange(len(sub))
    pairs = cKDTree(cands).query_pairs(radius_m, output_type="ndarray").astype(np.int64)
    words = packed_rows(sub) if packed is None else packed
    return np.flatnonzero(~_contained(words, np.ascontiguousarray(pairs)))
