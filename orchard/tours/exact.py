"""Exact tours by Held-Karp dynamic programming (compiled, :mod:`orchard.tours._kernels`).

``dp[S, j]`` is the cheapest path that leaves the anchor (the fixed start, or nothing
when both ends are free), visits exactly the DP nodes in bit set ``S`` and ends at DP
node ``j``. Subsets are processed in increasing order (every subset after its
subsets); a 12-node instance takes well under a millisecond.

The DP always runs over at most ``EXACT_MAX_NODES`` nodes: callers use it for
``n <= EXACT_MAX_NODES``. Ties are broken towards the lowest index (``argmin``),
so the result is deterministic.
"""

from __future__ import annotations

import numpy as np

from orchard.errors import InputError

EXACT_MAX_NODES = 13
"""Largest tour (number of nodes) :func:`held_karp_order` accepts: a shoulder and 12 apples."""


def held_karp_order(
    dist: np.ndarray, *, start: int | None, end: int | None, closed: bool
) -> np.ndarray:
    """An optimal visiting order (int64 node indices) for the tour problem on ``dist``.

    ``closed=True``: a cycle whose order starts at ``start`` (``end`` must be None).
    ``closed=False``: a Hamiltonian path, ``start``/``end`` fixed when given.
    ``dist`` is a validated square symmetric matrix (see :func:`orchard.tours.solve_tour`).
    """
    n = int(dist.shape[0])
    if n > EXACT_MAX_NODES:
        raise InputError(f"held_karp_order handles at most {EXACT_MAX_NODES} nodes, got {n}")
    if n <= 2:
        return _tiny_order(n, start, end)
    if not closed and start is None and end is not None:
        # Symmetric costs: solve from the fixed end and read the path backwards.
        return held_karp_order(dist, start=end, end=None, closed=False)[::-1].copy()
    anchor = 0 if closed and start is None else start
    nodes = np.array([v for v in range(n) if v != anchor], dtype=np.int64)
    b = nodes.size
    w = dist[np.ix_(nodes, nodes)]  # w[i, j] cost between DP nodes i and j
    init = np.zeros(b) if anchor is None else dist[anchor, nodes].astype(np.float64)
    if closed:
        final = dist[nodes, anchor].astype(np.float64)
    elif end is not None:
        final = np.full(b, np.inf)
        final[int(np.flatnonzero(nodes == end)[0])] = 0.0
    else:
        final = np.zeros(b)
    from orchard.tours._kernels import held_karp_dp  # numba: loaded on first use

    last, parent = held_karp_dp(np.ascontiguousarray(w), np.ascontiguousarray(init))
    full = (1 << b) - 1
    j = int(np.argmin(last + final))
    seq = []
    mask = full
    while mask:
        seq.append(j)
        prev = int(parent[mask, j])
        mask ^= 1 << j
        j = prev
    seq.reverse()
    body = nodes[np.array(seq, dtype=np.int64)]
    if anchor is None:
        return body
    return np.concatenate([np.array([anchor], dtype=np.int64), body])


def _tiny_order(n: int, start: int | None, end: int | None) -> np.ndarray:
    if n == 1:
        return np.zeros(1, dtype=np.int64)
    if start is not None:
        return np.array([start, 1 - start], dtype=np.int64)
    if end is not None:
        return np.array([1 - end, end], dtype=np.int64)
    return np.array([0, 1], dtype=np.int64)
