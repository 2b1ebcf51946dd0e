"""Local search on a cycle: sequential 3-opt moves, neighbour lists, don't-look bits.

The cycle is a Python list of node ids (``m`` nodes; costs as nested lists for fast
scalar access). Some edges may be *fixed*: no move ever removes them (the open-path
reduction glues the dummy node to a fixed start or end this way). The *dummy* node,
when there is one, is at zero cost from everybody; when it has no fixed edge, moving
it into the longest tour edge (the best place to break an open path) is an extra
move, tried whenever the queue runs empty.

Moves (:mod:`orchard.tours.three_opt`: 2-opt, and 3-opt including every Or-opt segment
move) are applied best-first per active node; a node goes back on the queue when one
of its tour edges changes. A move is applied only when its gain exceeds a relative
epsilon of the edges it touches, so the search cannot cycle on rounding noise.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from orchard.tours.three_opt import DEEP_NEIGHBOURS, REL_EPS, apply_three_opt, best_three_opt

NEIGHBOURS = 10
"""Candidate neighbours per node (the ``t3`` level of a move)."""


def neighbour_lists(cost: np.ndarray, dummy: int | None) -> list[list[int]]:
    """The ``NEIGHBOURS`` cheapest other nodes of every node (ties: lowest index)."""
    m = cost.shape[0]
    k = min(NEIGHBOURS, m - 1)
    masked = cost.astype(np.float64, copy=True)
    np.fill_diagonal(masked, np.inf)
    order = np.argsort(masked, axis=1, kind="stable")[:, :k]
    lists = [row.tolist() for row in order]
    if dummy is not None:
        lists[dummy] = []  # a move never starts by adding a zero-cost dummy edge
    return lists


class CycleSearch:
    """A cycle under local search; ``tour`` and ``pos`` (node -> index) stay consistent.

    ``near[u]``: ``(v, cost)`` for u's candidate neighbours, cheapest first;
    ``near_deep[u]``: the first ``DEEP_NEIGHBOURS`` of them.
    """

    def __init__(
        self,
        cost: np.ndarray,
        neighbours: list[list[int]],
        fixed: set[tuple[int, int]],
        dummy: int | None,
    ) -> None:
        self.cost_array = cost
        self.cost: list[list[float]] = cost.tolist()
        self.near = [[(v, self.cost[u][v]) for v in vs] for u, vs in enumerate(neighbours)]
        self.near_deep = [pairs[:DEEP_NEIGHBOURS] for pairs in self.near]
        self.fixed = fixed | {(b, a) for a, b in fixed}
        self.dummy = dummy
        self.free_dummy = dummy is not None and not any(dummy in edge for edge in fixed)
        self.tour: list[int] = []
        self.pos: list[int] = []

    def set_tour(self, tour: list[int]) -> None:
        self.tour = list(tour)
        self.pos = [0] * len(tour)
        for p, v in enumerate(self.tour):
            self.pos[v] = p

    def length(self) -> float:
        c, t = self.cost, self.tour
        return float(sum(c[t[p - 1]][t[p]] for p in range(len(t))))

    def succ(self, v: int) -> int:
        p = self.pos[v] + 1
        return self.tour[p if p < len(self.tour) else 0]

    def pred(self, v: int) -> int:
        return self.tour[self.pos[v] - 1]

    def two_opt_move(self, a: int, b: int, c: int, d: int) -> None:
        """Replace edges (a, b), (c, d) by (a, c), (b, d); b follows a as d follows c."""
        if self.succ(a) == b:
            self.reverse(self.pos[b], self.pos[c])
        else:
            self.reverse(self.pos[c], self.pos[b])

    def reverse(self, i: int, j: int) -> None:
        """Reverse the cyclic stretch of positions ``i..j`` (or, if shorter, the rest)."""
        tour, pos = self.tour, self.pos
        m = len(tour)
        span = (j - i) % m + 1
        if 2 * span > m:
            i, j, span = (j + 1) % m, (i - 1) % m, m - span
        for _ in range(span // 2):
            a, b = tour[i], tour[j]
            tour[i], tour[j] = b, a
            pos[b], pos[a] = i, j
            i = i + 1 if i + 1 < m else 0
            j = j - 1 if j > 0 else m - 1

    def optimise(self, active: list[int]) -> float:
        """Apply improving moves until no node on the queue has one; the total gain."""
        total = 0.0
        queue = deque(active)
        queued = [False] * len(self.tour)
        for v in active:
            queued[v] = True
        while True:
            while queue:
                v = queue.popleft()
                queued[v] = False
                gain, move = best_three_opt(self, v)
                if move is None:
                    continue
                total += gain
                for u in apply_three_opt(self, move):
                    if not queued[u]:
                        queued[u] = True
                        queue.append(u)
            gain, touched = self._relocate_break()
            if not touched:
                return total
            total += gain
            for u in touched:
                if not queued[u]:
                    queued[u] = True
                    queue.append(u)

    def _relocate_break(self) -> tuple[float, list[int]]:
        """Move a free dummy into the longest tour edge when that gains; gain, touched."""
        dummy, tour, c = self.dummy, self.tour, self.cost
        if dummy is None or not self.free_dummy:
            return 0.0, []
        t = np.asarray(tour)
        k = int(np.argmax(self.cost_array[t, np.roll(t, -1)]))
        a, b = tour[k], tour[(k + 1) % len(tour)]
        p, nx = self.pred(dummy), self.succ(dummy)
        gain = c[a][b] - c[p][nx]
        if dummy in (a, b) or not gain > REL_EPS * (c[a][b] + c[p][nx]):
            return 0.0, []
        rest = [v for v in tour if v != dummy]
        i = rest.index(b)
        rest.insert(i, dummy)  # a, dummy, b (rest[i - 1] is a: a and b stay adjacent)
        self.set_tour(rest)
        return gain, [dummy, p, nx, a, b]
