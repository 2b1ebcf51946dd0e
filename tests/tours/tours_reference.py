"""The pure-Python tour solvers that orchard used before the compiled kernels.

Kept as the oracles for ``test_tours_kernels.py``: the iterated 3-opt (three_opt.py,
local_search.py and heuristic.py of that version, joined; only the kick drawing was
made injectable) and the numpy-vectorised Held-Karp layer DP (``numpy_held_karp_dp``).
Fed the same kicks, the compiled search in :mod:`orchard.tours._kernels` must return
the same tour, and the compiled DP the same tables. ``kicks=None`` draws the kicks one
at a time from the generator exactly as the old solver did.
"""

from __future__ import annotations

from collections import deque

import numpy as np

REL_EPS = 1e-12
DEEP_NEIGHBOURS = 5
"""Candidates for ``t5`` (the third level)."""


Move = tuple[str, bool, tuple[int, ...]]
"""``(kind, forward, nodes)``: kind "2" (nodes t1..t4) or "3a"/"3b" (nodes t1..t6)."""


def best_three_opt(search: CycleSearch, t1: int) -> tuple[float, Move | None]:
    """The best improving sequential 2-opt/3-opt move that removes an edge at ``t1``."""
    c, tour, pos, fixed = search.cost, search.tour, search.pos, search.fixed
    near, near_deep = search.near, search.near_deep
    m = len(tour)
    has_fixed = bool(fixed)
    best_gain: float = 0.0
    best: Move | None = None
    row1 = c[t1]
    p1 = pos[t1]
    for fw in (True, False):
        step = 1 if fw else -1
        t2 = tour[(p1 + step) % m]
        if has_fixed and (t1, t2) in fixed:
            continue
        g0 = row1[t2]
        p2 = pos[t2]
        for t3, d23 in near[t2]:
            g1 = g0 - d23
            if g1 <= 0.0:
                break
            if t3 == t1:
                continue
            p3 = pos[t3]
            row3 = c[t3]
            off3 = ((p3 - p2) * step) % m  # walk distance t2 -> t3
            for case_a in (True, False):
                t4 = tour[(p3 - step) % m] if case_a else tour[(p3 + step) % m]
                if t4 == t2 or (has_fixed and (t3, t4) in fixed):
                    continue
                d34 = row3[t4]
                g2 = g1 + d34
                row4 = c[t4]
                if case_a:
                    # 2-opt closure: reverse the walk t2 .. t4.
                    old = g0 + d34
                    new = d23 + row4[t1]
                    gain = old - new
                    if gain > best_gain and gain > REL_EPS * (old + new):
                        best_gain, best = gain, ("2", fw, (t1, t2, t3, t4))
                off4 = ((pos[t4] - p2) * step) % m
                for t5, d45 in near_deep[t4]:
                    if g2 <= d45:
                        break
                    if t5 in (t1, t3):
                        continue
                    p5 = pos[t5]
                    off5 = ((p5 - p2) * step) % m
                    if case_a:
                        # After the 2-opt the walk t2..t4 is reversed; t6 is t5's new pred.
                        t6 = tour[(p5 + step) % m] if off5 < off4 else tour[(p5 - step) % m]
                        cands: tuple[int, ...] = (t6,) if t6 != t4 and t6 != t1 else ()
                    elif off5 >= off3:
                        continue  # t4 = succ(t3): t5 must lie on the walk t2 .. t3
                    elif off5 == 0:
                        cands = (tour[(p5 + step) % m],)
                    else:
                        cands = (tour[(p5 + step) % m], tour[(p5 - step) % m])
                    row5 = c[t5]
                    for t6 in cands:
                        if has_fixed and (t5, t6) in fixed:
                            continue
                        old = g0 + d34 + row5[t6]
                        new = d23 + d45 + row1[t6]
                        gain = old - new
                        if gain > best_gain and gain > REL_EPS * (old + new):
                            kind = "3a" if case_a else "3b"
                            best_gain, best = gain, (kind, fw, (t1, t2, t3, t4, t5, t6))
    return best_gain, best


def apply_three_opt(search: CycleSearch, move: Move) -> list[int]:
    """Carry out ``move`` (from :func:`best_three_opt`) as 1-3 flips; the touched nodes."""
    kind, fw, nodes = move
    if kind == "2":
        t1, t2, t3, t4 = nodes
        search.two_opt_move(t1, t2, t4, t3)
        return list(nodes)
    t1, t2, t3, t4, t5, t6 = nodes
    if kind == "3a":
        search.two_opt_move(t1, t2, t4, t3)
        search.two_opt_move(t1, t4, t6, t5)
    elif (search.succ(t5) if fw else search.pred(t5)) == t6:
        search.two_opt_move(t1, t2, t3, t4)
        search.two_opt_move(t1, t3, t6, t5)
        search.two_opt_move(t3, t5, t2, t4)
    else:
        search.two_opt_move(t1, t2, t6, t5)
        search.two_opt_move(t2, t5, t3, t4)
    return list(nodes)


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


KICK_SEGMENT = 30

Kicks = tuple[np.ndarray, np.ndarray]
"""Pre-drawn kicks: positions (k,) and segment lengths (k, 3)."""


def reference_order(
    dist: np.ndarray,
    *,
    start: int | None,
    end: int | None,
    closed: bool,
    seed: int,
    effort: int,
    kicks: Kicks | None = None,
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
    _iterate(search, np.random.default_rng(seed), effort, kicks)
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


def _iterate(
    search: CycleSearch, rng: np.random.Generator, effort: int, kicks: Kicks | None
) -> None:
    m = len(search.tour)
    if m < 8:
        return
    max_seg = max(1, min(KICK_SEGMENT, (m - 1) // 3))
    if kicks is not None:
        effort = len(kicks[0])
    for r in range(effort):
        saved_tour, saved_pos = list(search.tour), list(search.pos)
        if kicks is None:
            p = int(rng.integers(m))
            l1, l2, l3 = (int(v) for v in rng.integers(1, max_seg + 1, size=3))
        else:
            p = int(kicks[0][r])
            l1, l2, l3 = (int(v) for v in kicks[1][r])
        kicked = _double_bridge(search, p, l1, l2, l3)
        if kicked is None:
            continue
        delta, touched = kicked
        if search.optimise(touched) < delta:  # longer than before the kick: undo
            search.tour, search.pos = saved_tour, saved_pos


def _double_bridge(
    search: CycleSearch, p: int, l1: int, l2: int, l3: int
) -> tuple[float, list[int]] | None:
    """Local double bridge ``A B C D -> A D C B`` (B, C, D short): (length added, touched).

    None when it would cut a fixed edge.
    """
    tour, pos, c, m = search.tour, search.pos, search.cost, len(search.tour)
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


def numpy_held_karp_dp(w: np.ndarray, init: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Run the DP; return ``dp[full, :]`` and the parent table (``-1`` for first nodes)."""
    b = w.shape[0]
    size = 1 << b
    dp = np.full((size, b), np.inf)
    parent = np.full((size, b), -1, dtype=np.int64)
    bits = np.arange(b, dtype=np.int64)
    singles = np.left_shift(np.int64(1), bits)
    dp[singles, bits] = init
    masks = np.arange(size, dtype=np.int64)
    popcount = ((masks[:, None] >> bits[None, :]) & 1).sum(axis=1)
    wt = w.T  # wt[j, i] = w[i, j]
    for k in range(2, b + 1):
        layer = masks[popcount == k]
        prev = layer[:, None] ^ singles[None, :]  # (L, j): S without j (or with j if j not in S)
        cand = dp[prev] + wt[None, :, :]  # (L, j, i): reach i over S\{j}, then step i -> j
        best_i = np.argmin(cand, axis=2)
        best = np.take_along_axis(cand, best_i[:, :, None], axis=2)[:, :, 0]
        member = ((layer[:, None] >> bits[None, :]) & 1).astype(bool)
        best = np.where(member, best, np.inf)
        dp[layer] = best
        parent[layer] = np.where(member, best_i, -1)
    return dp[size - 1], parent
