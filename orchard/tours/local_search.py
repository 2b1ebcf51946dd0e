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

from orchard.tours.three_opt import REL_EPS, apply_three_opt, best_three_opt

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
    """A cycle under local search; ``tour`` and ``pos`` (node -> index) stay consistent."""

    def __init__(
        self,
        cost: np.ndarray,
        neighbours: list[list[int]],
        fixed: set[tuple[int, int]],
        dummy: int | None,
    ) -> None:
        self.cost_array = cost
        self.cost: list[list[float]] = cost.tolist()
        self.neighbours = neighbours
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

    def optimise(self, active: list[int]) -> None:
        """Apply improving moves until no node on the queue has one."""
        queue = deque(active)
        queued = [False] * len(self.tour)
        for v in active:
            queued[v] = True
        while True:
            while queue:
                v = queue.popleft()
                queued[v] = False
                _, move = best_three_opt(self, v)
                if move is None:
                    continue
                for u in apply_three_opt(self, move):
                    if not queued[u]:
                        queued[u] = True
                        queue.append(u)
            touched = self._relocate_break()
            if not touched:
                return
            for u in touched:
                if not queued[u]:
                    queued[u] = True
                    queue.append(u)

    def _relocate_break(self) -> list[int]:
        """Move a free dummy into the longest tour edge when that gains; the touched nodes."""
        dummy, tour, c = self.dummy, self.tour, self.cost
        if dummy is None or not self.free_dummy:
            return []
        t = np.asarray(tour)
        k = int(np.argmax(self.cost_array[t, np.roll(t, -1)]))
        a, b = tour[k], tour[(k + 1) % len(tour)]
        p, nx = self.pred(dummy), self.succ(dummy)
        if dummy in (a, b) or not c[a][b] - c[p][nx] > REL_EPS * (c[a][b] + c[p][nx]):
            return []
        rest = [v for v in tour if v != dummy]
        i = rest.index(b)
        rest.insert(i, dummy)  # a, dummy, b (rest[i - 1] is a: a and b stay adjacent)
        self.set_tour(rest)
        return [dummy, p, nx, a, b]
