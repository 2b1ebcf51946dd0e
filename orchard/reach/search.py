"""Shrinking a set cover by local search (weighted two-stage exchange).

Given a cover of ``k`` candidate sets, look for one of ``k - 1``: drop the set whose
loss (the weight of the apples only it covers) is smallest, then repeatedly swap:
remove the chosen set of least loss, add the set that covers the most weight of the
uncovered apples among the sets covering one uncovered apple, and raise the weight of
every apple still uncovered (so the search leaves local minima; after Gao et al.,
"An efficient local search heuristic with row weighting for the unicost set covering
problem", EJOR 2015). The budget is a number of swaps, and ties break by row index
and a seeded generator, so the result is deterministic.
"""

from __future__ import annotations

import numpy as np

SWAPS_PER_ZONE = 150  # swap budget of one attempt, per zone of the cover it starts from


def _search(
    cov: np.ndarray, start: list[int], swaps: int, rng: np.random.Generator
) -> list[int] | None:
    """A cover with ``len(start)`` sets found from ``start`` within ``swaps``, or None."""
    n = cov.shape[1]
    weight = np.ones(n)
    chosen = list(start)
    count = cov[chosen].sum(axis=0).astype(np.int64)
    last_added = -1
    for _ in range(swaps):
        uncovered = np.flatnonzero(count == 0)
        if len(uncovered) == 0:
            return sorted(chosen)
        only = count == 1
        loss = np.array([weight[cov[c] & only].sum() for c in chosen])
        if last_added in chosen and len(chosen) > 1:
            loss[chosen.index(last_added)] = np.inf
        out = chosen.pop(int(np.argmin(loss)))
        count -= cov[out]
        uncovered = np.flatnonzero(count == 0)
        j = uncovered[int(rng.integers(len(uncovered)))]
        rows = np.flatnonzero(cov[:, j])
        rows = rows[rows != out] if len(rows) > 1 else rows
        gain = (cov[rows][:, uncovered] * weight[uncovered]).sum(axis=1)
        add = int(rows[int(np.argmax(gain))])
        chosen.append(add)
        count += cov[add]
        last_added = add
        weight[count == 0] += 1.0
    return sorted(chosen) if np.all(count > 0) else None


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
        found = _search(cov, start, swaps, rng)
        if found is None:
            break
        best = found
    return np.asarray(best, dtype=np.int64)
