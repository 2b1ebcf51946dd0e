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
the benchmark yardstick. Measured while choosing (process CPU time on a shared 2-core
machine, 3 seeds x closed/open-free/open-fixed; mean/max gap to LKH-3, 100 kicks):
2-opt + Or-opt local search: n=40 0.14/0.53 %, n=200 1.10/2.22 %, 60/104 ms;
sequential 3-opt (this module): n=40 0.00/0.00 %, n=200 0.59/1.31 %, 49/97 ms; adding a
separate Or-opt pass to 3-opt cost ~50 % more time for no gain. Default effort
``max(50, 2 n)`` kicks; final numbers: ``benchmarks/results/tours.md``.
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
    current = search.length()
    max_seg = max(1, min(KICK_SEGMENT, (m - 1) // 3))
    for _ in range(effort):
        saved = list(search.tour)
        touched = _double_bridge(search, rng, max_seg)
        if touched is None:
            continue
        search.optimise(touched)
        length = search.length()
        if length <= current:
            current = length
        else:
            search.set_tour(saved)


def _double_bridge(search: CycleSearch, rng: np.random.Generator, max_seg: int) -> list[int] | None:
    """Local double bridge ``A B C D -> A D C B`` (B, C, D short); None if it cuts a fixed edge."""
    tour, m = search.tour, len(search.tour)
    p = int(rng.integers(m))
    l1, l2, l3 = (int(v) for v in rng.integers(1, max_seg + 1, size=3))
    rot = tour[p:] + tour[:p]
    k1, k2, k3 = l1, l1 + l2, l1 + l2 + l3
    cuts = [
        (rot[-1], rot[0]),
        (rot[k1 - 1], rot[k1]),
        (rot[k2 - 1], rot[k2]),
        (rot[k3 - 1], rot[k3]),
    ]
    if any(edge in search.fixed for edge in cuts):
        return None
    search.set_tour(rot[k2:k3] + rot[k1:k2] + rot[:k1] + rot[k3:])
    return [v for edge in cuts for v in edge]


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
