"""Maximum independent set helpers on a sparse symmetric graph (scipy CSR, no self loops).

Exact reductions (domination), greedy minimum-degree construction and an
iterated (1,2)-swap local search. Deterministic: ties break on the smallest
vertex index and the local search draws from a seeded generator.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.sparse import csr_matrix, identity

BITSET_MAX = 4_000  # graphs up to this many vertices are reduced on bit sets (n^2/8 bytes)


def reduce_dominated(adj: csr_matrix) -> np.ndarray:
    """Vertices kept after exhaustive domination reduction (sorted indices into adj).

    If the closed neighbourhood N[u] is a subset of N[v] (u and v adjacent),
    some maximum independent set avoids v, so v can be deleted; repeated until
    nothing changes. The independence number of the kept subgraph equals the
    original one.

    Graphs above ``BITSET_MAX`` vertices are kept whole: their reduction costs more
    than it saves (the sparse products on the nearly complete graph of one dense
    tree's 5,000 apples took minutes), and any independent set of the whole graph is
    as valid a bound.
    """
    if adj.shape[0] <= 1 or adj.shape[0] > BITSET_MAX:
        return np.arange(adj.shape[0])
    return reduce_dominated_bitset(adj)


def reduce_dominated_sparse(adj: csr_matrix) -> np.ndarray:
    """The domination reduction by sparse matrix products, any size: the reference the
    bit-set reduction is tested against (too slow for the planner on dense graphs)."""
    alive = np.arange(adj.shape[0])
    while len(alive) > 1:
        sub = adj[alive][:, alive].tocsr()
        closed = (sub + identity(len(alive), format="csr")).tocsr()
        size = np.asarray(closed.sum(axis=1)).ravel()
        inter = (closed @ closed).multiply(sub).tocoo()
        u, v, c = inter.row, inter.col, inter.data
        dom = (c == size[u]) & ((size[v] > size[u]) | (v > u))
        kill = np.unique(v[dom])
        if len(kill) == 0:
            break
        keep = np.ones(len(alive), dtype=bool)
        keep[kill] = False
        alive = alive[keep]
    return alive


def reduce_dominated_bitset(adj: csr_matrix) -> np.ndarray:
    """:func:`reduce_dominated` on bit sets of closed neighbourhoods (the same rounds and
    the same answer as :func:`reduce_dominated_sparse`; fastest on the nearly complete
    graphs of one tree's apples)."""
    n = adj.shape[0]
    words = (n + 63) // 64
    rows, cols = adj.nonzero()
    closed = np.zeros((n, words), dtype=np.uint64)
    every = np.arange(n)
    for r, c in ((rows, cols), (every, every)):
        np.bitwise_or.at(
            closed, (r, c // 64), np.left_shift(np.uint64(1), (c % 64).astype(np.uint64))
        )
    return np.flatnonzero(_reduce_bits(closed))


@numba.njit(cache=True, nogil=True)
def _popcount(x: np.uint64) -> int:
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return int((x * np.uint64(0x0101010101010101)) >> np.uint64(56))


@numba.njit(cache=True, nogil=True)
def _reduce_bits(closed: np.ndarray) -> np.ndarray:
    """Alive mask after the domination rounds (``closed``: bit rows of N[v], in place)."""
    n, w = closed.shape
    alive = np.ones(n, dtype=np.bool_)
    size = np.zeros(n, dtype=np.int64)
    kill = np.zeros(n, dtype=np.bool_)
    while True:
        for v in range(n):
            if alive[v]:
                c = 0
                for k in range(w):
                    c += _popcount(closed[v, k])
                size[v] = c
        any_kill = False
        for u in range(n):
            if not alive[u]:
                continue
            for v in range(n):
                if v == u or not alive[v] or kill[v]:
                    continue
                if not (closed[u, v // 64] >> np.uint64(v % 64)) & np.uint64(1):
                    continue  # not adjacent
                if not (size[v] > size[u] or v > u):
                    continue
                inside = True
                for k in range(w):
                    if closed[u, k] & ~closed[v, k]:
                        inside = False
                        break
                if inside:
                    kill[v] = True
                    any_kill = True
        if not any_kill:
            break
        n_alive = 0
        for v in range(n):
            if kill[v]:
                alive[v] = False
                kill[v] = False
                bit = ~(np.uint64(1) << np.uint64(v % 64))
                for x in range(n):
                    closed[x, v // 64] &= bit
            if alive[v]:
                n_alive += 1
        if n_alive <= 1:
            break
    return alive


def greedy_mis(adj: csr_matrix) -> np.ndarray:
    """Minimum-degree greedy independent set (sorted vertex indices)."""
    n = adj.shape[0]
    alive = np.ones(n, dtype=bool)
    chosen: list[int] = []
    deg = np.asarray(adj.sum(axis=1)).ravel().astype(np.int64)
    while alive.any():
        cand = np.flatnonzero(alive)
        v = int(cand[np.argmin(deg[cand])])
        chosen.append(v)
        nbrs = adj.indices[adj.indptr[v] : adj.indptr[v + 1]]
        gone = np.concatenate([[v], nbrs[alive[nbrs]]])
        alive[gone] = False
        # every alive vertex loses one degree per removed neighbour
        lost = np.asarray(adj[gone].sum(axis=0)).ravel().astype(np.int64)
        deg -= lost
    return np.sort(np.asarray(chosen, dtype=np.int64))


def _local_search(
    adj: np.ndarray, in_set: np.ndarray, tight: np.ndarray, around: np.ndarray
) -> None:
    """Add free vertices and apply (1,2)-swaps, starting near ``around``; in place."""
    stack = [int(v) for v in around]
    while stack:
        u = stack.pop()
        if not in_set[u]:
            continue
        ones = np.flatnonzero(adj[u] & (tight == 1) & ~in_set)
        if ones.size < 2:
            continue
        sub = adj[np.ix_(ones, ones)]
        free_pairs = np.argwhere(~sub & ~np.eye(ones.size, dtype=bool))
        if free_pairs.size == 0:
            continue
        a, b = int(ones[free_pairs[0, 0]]), int(ones[free_pairs[0, 1]])
        in_set[u] = False
        tight[adj[u]] -= 1
        for w in (a, b):
            in_set[w] = True
            tight[adj[w]] += 1
        # vertices freed by removing u may now be addable
        for f in np.flatnonzero(adj[u] & (tight == 0) & ~in_set):
            if tight[f] == 0 and not in_set[f]:
                in_set[f] = True
                tight[adj[f]] += 1
        stack.extend(int(x) for x in np.flatnonzero(in_set & (adj[a] | adj[b]).any(axis=0)))
        stack.extend([a, b])


def iterated_local_search(
    adj: np.ndarray, start: np.ndarray, iterations: int, seed: int
) -> np.ndarray:
    """Iterated local search for a large independent set (Andrade, Resende, Werneck 2012).

    ``adj`` is a dense boolean adjacency matrix. Each iteration forces one
    random outside vertex into the set (dropping its neighbours), runs the
    swap local search around it, and keeps the result when it is not smaller
    (plateau moves allowed). Returns the best set seen, sorted.
    """
    n = adj.shape[0]
    rng = np.random.default_rng(seed)
    in_set = np.zeros(n, dtype=bool)
    in_set[start] = True
    tight = adj[:, in_set].sum(axis=1).astype(np.int64)
    _local_search(adj, in_set, tight, np.flatnonzero(in_set))
    best = in_set.copy()
    for _ in range(iterations):
        outside = np.flatnonzero(~in_set)
        if outside.size == 0:
            break
        trial, trial_tight = in_set.copy(), tight.copy()
        v = int(outside[rng.integers(outside.size)])
        for u in np.flatnonzero(adj[v] & trial):
            trial[u] = False
            trial_tight[adj[u]] -= 1
        trial[v] = True
        trial_tight[adj[v]] += 1
        for w in np.flatnonzero((trial_tight == 0) & ~trial):
            if trial_tight[w] == 0:
                trial[w] = True
                trial_tight[adj[w]] += 1
        _local_search(adj, trial, trial_tight, np.flatnonzero(trial))
        if trial.sum() >= in_set.sum():
            in_set, tight = trial, trial_tight
            if in_set.sum() > best.sum():
                best = in_set.copy()
    return np.flatnonzero(best).astype(np.int64)
