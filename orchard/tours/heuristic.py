"""Deterministic iterated local search for tours too large for Held-Karp.

Construction: nearest neighbour from the fixed start (or node 0). Local search:
sequential 3-opt moves, which contain every 2-opt move and every Or-opt segment move
(segments of any length, both orientations), over 10-nearest-neighbour candidate lists
(5 at the third level) with don't-look bits (:mod:`orchard.tours.local_search`).
Iterated local search: ``effort`` kicks, each a *local* double bridge (three adjacent
segments of 1-``KICK_SEGMENT`` nodes, a 4-edge change 3-opt cannot undo, drawn from
``np.random.default_rng(seed)``) followed by local search from the 8 touched nodes;
the kicked tour is kept when it is no longer than the current one, otherwise undone.
Budgets are kick counts, never wall time: same input + seed => same tour.

Open paths become cycles with one dummy node at zero cost from everybody; a fixed start
or end is an edge to the dummy that no move may remove (no big-M penalties, so large
penalty costs in ``dist`` keep full float resolution).

Why our own code: the maintained permissive solvers measured in the field notes are not
repeatable under a budget (fast-tsp: time budget only) or are slower per small call for
less quality (OR-Tools local search, PyVRP); LKH-3 (elkai) is non-commercial and only
the benchmark yardstick. While choosing (3 seeds x closed/open/fixed-ends, 100 kicks,
mean/max gap to LKH-3, process CPU time): 2-opt + Or-opt local search gave n=40
0.14/0.53 %, n=200 1.10/2.22 % in 60/104 ms; sequential 3-opt (this module) n=40
0.00/0.00 %, n=200 0.59/1.31 % in 49/97 ms; a separate Or-opt pass on top of 3-opt cost
about 50 % more time for no gain; a 3-edge "double bridge" (segment swap) is undone by
3-opt, hence the 4-edge kick.

Final benchmark (``benchmarks/results/tours.md``, 5 seeds x 3 modes per size, default
effort ``max(50, 2 n)``): gap to LKH-3 at most 0.954 % (mean <= 0.44 % per size and
mode), 0 % at n <= 50 except 0.11-0.14 % means on the 0.85 m ball at n = 40-60; on
n <= 12 the heuristic alone matched Held-Karp on every instance. CPU per call:
n = 40 34-45 ms, n = 200 294-424 ms (shared, loaded 2-core machine).
"""

from __future__ import annotations

import numpy as np

from orchard.tours.local_search import CycleSearch, neighbour_lists

KICK_SEGMENT = 30
"""Longest segment a double-bridge kick moves."""


def default_effort(n: int) -> int:
    """Kicks used when the caller gives no ``effort``: ``max(50, 2 n)``."""
    return max(50, 2 * n)


def heuristic_order(
    dist: np.ndarray,
    *,
    start: int | None,
    end: int | None,
    closed: bool,
    seed: int,
    effort: int,
) -> np.ndarray:
    """A good visiting order (int64) for the tour problem on ``dist`` (validated, n >= 3).

    Same semantics as :func:`orchard.tours.solve_tour`; ``effort`` is the number of kicks.
    """
    n = int(dist.shape[0])
    if closed:
        cost = np.array(dist, dtype=np.float64)
        dummy = None
        fixed: set[tuple[int, int]] = set()
    else:
        cost = np.zeros((n + 1, n + 1))
        cost[:n, :n] = dist
        dummy = n
        fixed = {(dummy, v) for v in (start, end) if v is not None}
    np.fill_diagonal(cost, 0.0)
    search = CycleSearch(cost, neighbour_lists(cost, dummy), fixed, dummy)
    search.set_tour(_nearest_neighbour(cost, start, end, dummy))
    search.optimise(list(search.tour))
    _iterate(search, np.random.default_rng(seed), effort)
    return _read_order(search.tour, start, end, closed, dummy)


def _nearest_neighbour(
    cost: np.ndarray, start: int | None, end: int | None, dummy: int | None
) -> list[int]:
    """NN cycle: (dummy,) fixed start or end (or node 0), nearest unvisited, (fixed end)."""
    m = cost.shape[0]
    free = np.ones(m, dtype=bool)
    tour = []
    if dummy is not None:
        tour.append(dummy)
        free[dummy] = False
    last = end if (dummy is not None and start is not None) else None
    if last is not None:
        free[last] = False
    v = start if start is not None else (end if end is not None and dummy is not None else 0)
    while True:
        tour.append(v)
        free[v] = False
        if not free.any():
            break
        v = int(np.argmin(np.where(free, cost[v], np.inf)))
    if last is not None:
        tour.append(last)
    return tour


def _iterate(search: CycleSearch, rng: np.random.Generator, effort: int) -> None:
    m = len(search.tour)
    if m < 8:
        return
    max_seg = max(1, min(KICK_SEGMENT, (m - 1) // 3))
    for _ in range(effort):
        saved_tour, saved_pos = list(search.tour), list(search.pos)
        kicked = _double_bridge(search, rng, max_seg)
        if kicked is None:
            continue
        delta, touched = kicked
        if search.optimise(touched) < delta:  # longer than before the kick: undo
            search.tour, search.pos = saved_tour, saved_pos


def _double_bridge(
    search: CycleSearch, rng: np.random.Generator, max_seg: int
) -> tuple[float, list[int]] | None:
    """Local double bridge ``A B C D -> A D C B`` (B, C, D short): (length added, touched).

    None when it would cut a fixed edge.
    """
    tour, pos, c, m = search.tour, search.pos, search.cost, len(search.tour)
    p = int(rng.integers(m))
    l1, l2, l3 = (int(v) for v in rng.integers(1, max_seg + 1, size=3))
    k1, k2, k3 = l1, l1 + l2, l1 + l2 + l3
    window = [tour[(p + i) % m] for i in range(k3 + 1)]  # B C D and the first node of A
    a_end = tour[p - 1]
    b0, b1, c0, c1, d0, d1, a0 = (
        window[0], window[k1 - 1], window[k1], window[k2 - 1], window[k2], window[k3 - 1],
        window[k3],
    )  # fmt: skip
    cuts = [(a_end, b0), (b1, c0), (c1, d0), (d1, a0)]
    if any(edge in search.fixed for edge in cuts):
        return None
    removed = c[a_end][b0] + c[b1][c0] + c[c1][d0] + c[d1][a0]
    added = c[a_end][d0] + c[d1][c0] + c[c1][b0] + c[b1][a0]
    for i, v in enumerate(window[k2:k3] + window[k1:k2] + window[:k1]):
        q = (p + i) % m
        tour[q] = v
        pos[v] = q
    return added - removed, [v for edge in cuts for v in edge]


def _read_order(
    tour: list[int], start: int | None, end: int | None, closed: bool, dummy: int | None
) -> np.ndarray:
    """Rotate/orient the cycle: closed from ``start`` (or 0); open with the dummy dropped."""
    if dummy is None:
        k = tour.index(0 if start is None else start)
        return np.array(tour[k:] + tour[:k], dtype=np.int64)
    k = tour.index(dummy)
    seq = tour[k + 1 :] + tour[:k]
    if (start is not None and seq[0] != start) or (
        start is None and end is not None and seq[-1] != end
    ):
        seq.reverse()
    return np.array(seq, dtype=np.int64)
