"""Deterministic iterated local search for tours too large for Held-Karp.

Construction: nearest neighbour from the fixed start (or node 0). Local search:
sequential 3-opt moves, which contain every 2-opt move and every Or-opt segment move
(segments of any length, both orientations), over 10-nearest-neighbour candidate lists
(5 at the third level) and a FIFO queue of active nodes (don't-look bits).
Iterated local search: ``effort`` kicks, each a *local* double bridge (three adjacent
segments of 1-``KICK_SEGMENT`` nodes, a 4-edge change 3-opt cannot undo; all kicks are
drawn up front from ``np.random.default_rng(seed)``, :func:`draw_kicks`) followed by
local search from the 8 touched nodes; the kicked tour is kept when it is no longer
than the current one, otherwise undone. Budgets are kick counts, never wall time:
same input + seed => same tour.

The search runs compiled (numba, :mod:`orchard.tours._kernels`); this module prepares
the arrays and reads the result. The compiled search is the former pure-Python search
move for move (``tests/tours/tours_reference.py`` keeps that one as the oracle).

Open paths become cycles with one dummy node at zero cost from everybody; a fixed start
or end is an edge to the dummy that no move may remove (no big-M penalties, so large
penalty costs in ``dist`` keep full float resolution).

Why our own code: the maintained permissive solvers measured in the field notes are not
repeatable under a budget (fast-tsp: time budget only) or are slower per small call for
less quality (OR-Tools local search, PyVRP); LKH-3 (elkai) is non-commercial and only
the benchmark yardstick. While choosing (3 seeds x closed/open/fixed-ends, 100 kicks,
mean/max gap to LKH-3, process CPU time): 2-opt + Or-opt local search gave n=40
0.14/0.53 %, n=200 1.10/2.22 % in 60/104 ms; sequential 3-opt (this search) n=40
0.00/0.00 %, n=200 0.59/1.31 % in 49/97 ms; a separate Or-opt pass on top of 3-opt cost
about 50 % more time for no gain; a 3-edge "double bridge" (segment swap) is undone by
3-opt, hence the 4-edge kick.

Benchmark of the compiled search (``benchmarks/results/tours.md``, 5 seeds x 3 modes
per size, default effort ``max(50, 2 n)``): gap to LKH-3 at most 0.954 % (mean <= 0.44 %
per size and mode, 0.068 % over all instances above Held-Karp's range); up to 13
nodes the heuristic alone matched Held-Karp on every instance. CPU per
``tour_of_points`` call: 0.7 ms at 30 apples, 4.7 ms at 120 (the pure-Python search:
9.9 and 59 ms, ``benchmarks/results/tours_speed.md``; see ``docs/tours.md``).
"""

from __future__ import annotations

import numpy as np

KICK_SEGMENT = 30
"""Longest segment a double-bridge kick moves."""

NEIGHBOURS = 10
"""Candidate neighbours per node (the ``t3`` level of a move)."""

DEEP_NEIGHBOURS = 5
"""Candidates for ``t5`` (the third level)."""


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
    from orchard.tours import _kernels  # numba: imported (and loaded) on first use

    n = int(dist.shape[0])
    if closed:
        cost = np.array(dist, dtype=np.float64)
        dummy = -1
    else:
        cost = np.zeros((n + 1, n + 1))
        cost[:n, :n] = dist
        dummy = n
    np.fill_diagonal(cost, 0.0)
    m = cost.shape[0]
    fixed = np.zeros((m, m), dtype=np.bool_)
    if dummy >= 0:
        for v in (start, end):
            if v is not None:
                fixed[dummy, v] = fixed[v, dummy] = True
    free_dummy = dummy >= 0 and start is None and end is None
    near, near_len = neighbour_lists(cost, dummy)
    last = end if (dummy >= 0 and start is not None and end is not None) else -1
    if start is not None:
        first = start
    elif end is not None and dummy >= 0:
        first = end
    else:
        first = 0
    tour = _kernels.nearest_neighbour(cost, first, last, dummy)
    kick_pos, kick_len = draw_kicks(m, seed, effort)
    tour = _kernels.iterated_three_opt(
        cost, tour, near, near_len, DEEP_NEIGHBOURS, fixed, dummy, free_dummy, kick_pos, kick_len
    )
    return _read_order(tour.tolist(), start, end, closed, None if dummy < 0 else dummy)


def draw_kicks(m: int, seed: int, effort: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``effort`` kicks for a cycle of ``m`` nodes: start positions (effort,) and
    segment lengths (effort, 3), all drawn up front from ``np.random.default_rng(seed)``.

    No kicks below 8 nodes (too small for three segments and a rest).
    """
    if m < 8 or effort == 0:
        return np.zeros(0, dtype=np.int64), np.ones((0, 3), dtype=np.int64)
    max_seg = max(1, min(KICK_SEGMENT, (m - 1) // 3))
    rng = np.random.default_rng(seed)
    kick_pos = rng.integers(m, size=effort, dtype=np.int64)
    kick_len = rng.integers(1, max_seg + 1, size=(effort, 3), dtype=np.int64)
    return kick_pos, kick_len


def neighbour_lists(cost: np.ndarray, dummy: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``NEIGHBOURS`` cheapest other nodes of every node (ties: lowest index), as an
    (m, k) int64 array and the number of valid entries per row (0 for the dummy: a move
    never starts by adding a zero-cost dummy edge).
    """
    m = cost.shape[0]
    k = min(NEIGHBOURS, m - 1)
    masked = cost.astype(np.float64, copy=True)
    np.fill_diagonal(masked, np.inf)
    near = np.ascontiguousarray(np.argsort(masked, axis=1, kind="stable")[:, :k], dtype=np.int64)
    near_len = np.full(m, k, dtype=np.int64)
    if dummy >= 0:
        near_len[dummy] = 0
    return near, near_len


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
