"""Maximum independent set helpers on a sparse symmetric graph (scipy CSR, no self loops).

Exact reductions (domination), greedy minimum-degree construction and an
iterated (1,2)-swap local search. Deterministic: ties break on the smallest
vertex index and the local search draws from a seeded generator.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix, identity


def reduce_dominated(adj: csr_matrix) -> np.ndarray:
    """Vertices kept after exhaustive domination reduction (sorted indices into adj).

    If the closed neighbourhood N[u] is a subset of N[v] (u and v adjacent),
    some maximum independent set avoids v, so v can be deleted; repeated until
    nothing changes. The independence number of the kept subgraph equals the
    original one.
    """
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
