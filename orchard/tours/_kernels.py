"""Numba-compiled tour kernels: Held-Karp DP, nearest neighbour, iterated 3-opt.

These are array translations of the pure-Python search that orchard used before
(``tests/tours/reference_three_opt.py`` keeps it as the test oracle): the same moves,
the same candidate order, the same tie-breaks and the same floating-point operations
in the same order, so given the same kicks they return the same tour (tested).
Compiled with ``cache=True`` (the machine code is kept in ``__pycache__``, or in
numba's user-wide cache when that folder is read-only) and without ``fastmath``, so
results follow IEEE double arithmetic exactly and are repeatable.

Cycle state: ``tour`` (position -> node) and ``pos`` (node -> position), int64.
``near[u, :near_len[u]]``: u's candidate neighbours, cheapest first; the first
``deep`` of them are the third-level candidates. ``fixed[u, v]``: the edge (u, v) may
never be removed. ``dummy`` (-1 for none) is a zero-cost node; when ``free_dummy`` it
may be moved into the longest tour edge.
"""

from __future__ import annotations

import numpy as np
from numba import njit

REL_EPS = 1e-12
"""A move is applied only when its gain exceeds this fraction of the edges it touches."""


# --------------------------------------------------------------------------- Held-Karp


@njit(cache=True)
def held_karp_dp(w: np.ndarray, init: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``dp[full, :]`` and the parent table of the Held-Karp DP over the nodes of ``w``.

    ``dp[S, j]``: cheapest path from the anchor (cost ``init[i]`` to its first node i)
    through exactly the nodes of bit set ``S``, ending at ``j``. Ties go to the lowest
    predecessor index. ``parent[S, j] = -1`` for first nodes and non-members.
    """
    b = w.shape[0]
    size = 1 << b
    wt = np.ascontiguousarray(w.T)  # wt[j, i] = w[i, j]: rows read contiguously
    dp = np.full((size, b), np.inf)
    parent = np.full((size, b), -1, dtype=np.int64)
    for j in range(b):
        dp[1 << j, j] = init[j]
    for s in range(1, size):
        if s & (s - 1) == 0:
            continue  # a single node: set above
        for j in range(b):
            if not (s >> j) & 1:
                continue
            prev = s ^ (1 << j)
            best = np.inf
            arg = 0
            # Every i, members or not: dp[prev, i] is inf unless i is in prev, and a
            # branch-free loop is faster than skipping. Strict < keeps the lowest index.
            for i in range(b):
                cand = dp[prev, i] + wt[j, i]
                if cand < best:
                    best = cand
                    arg = i
            dp[s, j] = best
            parent[s, j] = arg
    return dp[size - 1].copy(), parent


# ----------------------------------------------------------------- nearest neighbour


@njit(cache=True)
def nearest_neighbour(cost: np.ndarray, first: int, last: int, dummy: int) -> np.ndarray:
    """NN cycle: (dummy,) ``first``, nearest unvisited (lowest index on ties), (``last``).

    ``dummy`` and ``last`` are -1 when absent.
    """
    m = cost.shape[0]
    free = np.ones(m, dtype=np.bool_)
    tour = np.empty(m, dtype=np.int64)
    k = 0
    if dummy >= 0:
        tour[k] = dummy
        k += 1
        free[dummy] = False
    if last >= 0:
        free[last] = False
    remaining = m - k - (1 if last >= 0 else 0)
    v = first
    while True:
        tour[k] = v
        k += 1
        free[v] = False
        remaining -= 1
        if remaining == 0:
            break
        best = np.inf
        arg = -1
        for u in range(m):
            if free[u] and (arg < 0 or cost[v, u] < best):
                best = cost[v, u]
                arg = u
        v = arg
    if last >= 0:
        tour[k] = last
    return tour


# ------------------------------------------------------------------------- 3-opt moves


@njit(cache=True)
def _reverse(tour: np.ndarray, pos: np.ndarray, i: int, j: int) -> None:
    """Reverse the cyclic stretch of positions ``i..j`` (or, if shorter, the rest)."""
    m = tour.shape[0]
    span = (j - i + m) % m + 1
    if 2 * span > m:
        i, j, span = (j + 1) % m, (i - 1 + m) % m, m - span
    for _ in range(span // 2):
        a = tour[i]
        b = tour[j]
        tour[i] = b
        tour[j] = a
        pos[b] = i
        pos[a] = j
        i = i + 1 if i + 1 < m else 0
        j = j - 1 if j > 0 else m - 1


@njit(cache=True)
def _succ(tour: np.ndarray, pos: np.ndarray, v: int) -> int:
    p = pos[v] + 1
    return tour[p if p < tour.shape[0] else 0]


@njit(cache=True)
def _pred(tour: np.ndarray, pos: np.ndarray, v: int) -> int:
    p = pos[v] - 1
    return tour[p if p >= 0 else tour.shape[0] - 1]


@njit(cache=True)
def _two_opt_move(tour: np.ndarray, pos: np.ndarray, a: int, b: int, c: int, d: int) -> None:
    """Replace edges (a, b), (c, d) by (a, c), (b, d); b follows a as d follows c."""
    if _succ(tour, pos, a) == b:
        _reverse(tour, pos, pos[b], pos[c])
    else:
        _reverse(tour, pos, pos[c], pos[b])


@njit(cache=True)
def best_move(
    c: np.ndarray,
    tour: np.ndarray,
    pos: np.ndarray,
    near: np.ndarray,
    near_len: np.ndarray,
    deep: int,
    fixed: np.ndarray,
    has_fixed: bool,
    t1: int,
    out: np.ndarray,
) -> float:
    """The best improving sequential 2-opt/3-opt move that removes an edge at ``t1``.

    Returns its gain (0.0 when none) and writes the move to ``out``: ``out[0]`` the
    kind (-1 none, 0 two-opt with nodes t1..t4, 1 case "3a", 2 case "3b" with t1..t6),
    ``out[1]`` 1 for forward, ``out[2:8]`` the nodes. See ``orchard.tours.heuristic``.
    """
    m = tour.shape[0]
    best_gain = 0.0
    out[0] = -1
    p1 = pos[t1]
    for fwi in range(2):
        step = 1 if fwi == 0 else -1
        t2 = tour[(p1 + step + m) % m]
        if has_fixed and fixed[t1, t2]:
            continue
        g0 = c[t1, t2]
        p2 = pos[t2]
        for k3 in range(near_len[t2]):
            t3 = near[t2, k3]
            d23 = c[t2, t3]
            g1 = g0 - d23
            if g1 <= 0.0:
                break
            if t3 == t1:
                continue
            p3 = pos[t3]
            off3 = ((p3 - p2) * step + m) % m  # walk distance t2 -> t3
            for ca in range(2):
                case_a = ca == 0
                t4 = tour[(p3 - step + m) % m] if case_a else tour[(p3 + step + m) % m]
                if t4 == t2 or (has_fixed and fixed[t3, t4]):
                    continue
                d34 = c[t3, t4]
                g2 = g1 + d34
                if case_a:
                    # 2-opt closure: reverse the walk t2 .. t4.
                    old = g0 + d34
                    new = d23 + c[t4, t1]
                    gain = old - new
                    if gain > best_gain and gain > REL_EPS * (old + new):
                        best_gain = gain
                        out[0] = 0
                        out[1] = 1 if step == 1 else 0
                        out[2] = t1
                        out[3] = t2
                        out[4] = t3
                        out[5] = t4
                off4 = ((pos[t4] - p2) * step + m) % m
                n5 = min(deep, near_len[t4])
                for k5 in range(n5):
                    t5 = near[t4, k5]
                    d45 = c[t4, t5]
                    if g2 <= d45:
                        break
                    if t5 in (t1, t3):
                        continue
                    p5 = pos[t5]
                    off5 = ((p5 - p2) * step + m) % m
                    nc = 0
                    c0 = -1
                    c1 = -1
                    if case_a:
                        # After the 2-opt the walk t2..t4 is reversed; t6 is t5's new pred.
                        t6 = tour[(p5 + step + m) % m] if off5 < off4 else tour[(p5 - step + m) % m]
                        if t6 != t4 and t6 != t1:
                            nc = 1
                            c0 = t6
                    elif off5 >= off3:
                        continue  # t4 = succ(t3): t5 must lie on the walk t2 .. t3
                    elif off5 == 0:
                        nc = 1
                        c0 = tour[(p5 + step + m) % m]
                    else:
                        nc = 2
                        c0 = tour[(p5 + step + m) % m]
                        c1 = tour[(p5 - step + m) % m]
                    for ci in range(nc):
                        t6 = c0 if ci == 0 else c1
                        if has_fixed and fixed[t5, t6]:
                            continue
                        old = g0 + d34 + c[t5, t6]
                        new = d23 + d45 + c[t1, t6]
                        gain = old - new
                        if gain > best_gain and gain > REL_EPS * (old + new):
                            best_gain = gain
                            out[0] = 1 if case_a else 2
                            out[1] = 1 if step == 1 else 0
                            out[2] = t1
                            out[3] = t2
                            out[4] = t3
                            out[5] = t4
                            out[6] = t5
                            out[7] = t6
    return best_gain


@njit(cache=True)
def apply_move(tour: np.ndarray, pos: np.ndarray, mv: np.ndarray) -> int:
    """Carry out the move ``mv`` (from :func:`best_move`) as 1-3 flips; nodes touched."""
    kind = mv[0]
    t1, t2, t3, t4 = mv[2], mv[3], mv[4], mv[5]
    if kind == 0:
        _two_opt_move(tour, pos, t1, t2, t4, t3)
        return 4
    t5, t6 = mv[6], mv[7]
    if kind == 1:
        _two_opt_move(tour, pos, t1, t2, t4, t3)
        _two_opt_move(tour, pos, t1, t4, t6, t5)
        return 6
    nxt = _succ(tour, pos, t5) if mv[1] == 1 else _pred(tour, pos, t5)
    if nxt == t6:
        _two_opt_move(tour, pos, t1, t2, t3, t4)
        _two_opt_move(tour, pos, t1, t3, t6, t5)
        _two_opt_move(tour, pos, t3, t5, t2, t4)
    else:
        _two_opt_move(tour, pos, t1, t2, t6, t5)
        _two_opt_move(tour, pos, t2, t5, t3, t4)
    return 6


@njit(cache=True)
def _set_pos(tour: np.ndarray, pos: np.ndarray) -> None:
    for p in range(tour.shape[0]):
        pos[tour[p]] = p


@njit(cache=True)
def _push(queue: np.ndarray, queued: np.ndarray, tail: int, size: int, v: int) -> tuple[int, int]:
    if not queued[v]:
        queued[v] = True
        queue[tail] = v
        tail = tail + 1 if tail + 1 < queue.shape[0] else 0
        size += 1
    return tail, size


@njit(cache=True)
def _relocate_break(
    c: np.ndarray, tour: np.ndarray, pos: np.ndarray, dummy: int, touched: np.ndarray
) -> float:
    """Move the free dummy into the longest tour edge when that gains; the gain (0: no).

    On success ``tour``/``pos`` are rebuilt (the tour without the dummy, starting where it
    started, with the dummy inserted before the edge's second node) and ``touched``
    receives the dummy, its old neighbours and the edge's ends.
    """
    m = tour.shape[0]
    k = 0
    longest = -np.inf
    for p in range(m):
        e = c[tour[p], tour[p + 1 if p + 1 < m else 0]]
        if e > longest:
            longest = e
            k = p
    a = tour[k]
    b = tour[(k + 1) % m]
    p0 = _pred(tour, pos, dummy)
    nx = _succ(tour, pos, dummy)
    gain = c[a, b] - c[p0, nx]
    if dummy in (a, b) or not gain > REL_EPS * (c[a, b] + c[p0, nx]):
        return 0.0
    rest = np.empty(m, dtype=np.int64)
    q = 0
    for p in range(m):
        v = tour[p]
        if v == dummy:
            continue
        if v == b:
            rest[q] = dummy
            q += 1
        rest[q] = v
        q += 1
    tour[:] = rest
    _set_pos(tour, pos)
    touched[0], touched[1], touched[2], touched[3], touched[4] = dummy, p0, nx, a, b
    return gain


@njit(cache=True)
def optimise(
    c: np.ndarray,
    tour: np.ndarray,
    pos: np.ndarray,
    near: np.ndarray,
    near_len: np.ndarray,
    deep: int,
    fixed: np.ndarray,
    has_fixed: bool,
    dummy: int,
    free_dummy: bool,
    active: np.ndarray,
) -> float:
    """Apply improving moves until no node on the FIFO queue has one; the total gain.

    The queue starts with ``active`` (in that order); a node whose tour edges a move
    changes is appended when not already queued. When the queue runs empty a free dummy
    is moved into the longest edge if that gains, and the search goes on.
    """
    m = tour.shape[0]
    # FIFO ring. ``active`` may repeat a node: every copy is queued (as a deque would).
    cap = 2 * (m + active.shape[0]) + 8
    queue = np.empty(cap, dtype=np.int64)
    queued = np.zeros(m, dtype=np.bool_)
    head = 0
    tail = 0
    size = 0
    for v in active:
        queued[v] = True
        queue[tail] = v
        tail += 1
        size += 1
    mv = np.empty(8, dtype=np.int64)
    moved = np.empty(5, dtype=np.int64)
    total = 0.0
    while True:
        while size > 0:
            v = queue[head]
            head = head + 1 if head + 1 < cap else 0
            size -= 1
            queued[v] = False
            gain = best_move(c, tour, pos, near, near_len, deep, fixed, has_fixed, v, mv)
            if mv[0] < 0:
                continue
            total += gain
            touched = apply_move(tour, pos, mv)
            for k in range(touched):
                tail, size = _push(queue, queued, tail, size, mv[2 + k])
        if dummy < 0 or not free_dummy:
            return total
        gain = _relocate_break(c, tour, pos, dummy, moved)
        if gain == 0.0:
            return total
        total += gain
        for k in range(5):
            tail, size = _push(queue, queued, tail, size, moved[k])


# -------------------------------------------------------------- iterated local search


@njit(cache=True)
def _double_bridge(
    c: np.ndarray,
    tour: np.ndarray,
    pos: np.ndarray,
    fixed: np.ndarray,
    has_fixed: bool,
    p: int,
    l1: int,
    l2: int,
    l3: int,
    touched: np.ndarray,
) -> tuple[bool, float]:
    """Local double bridge ``A B C D -> A D C B`` at position ``p`` with segment lengths
    ``l1, l2, l3``: (done, length added); not done when it would cut a fixed edge.

    ``touched`` receives the 8 endpoints of the 4 removed edges.
    """
    m = tour.shape[0]
    k1 = l1
    k2 = l1 + l2
    k3 = l1 + l2 + l3
    window = np.empty(k3 + 1, dtype=np.int64)  # B C D and the first node of A
    for i in range(k3 + 1):
        window[i] = tour[(p + i) % m]
    a_end = tour[p - 1 if p > 0 else m - 1]
    b0 = window[0]
    b1 = window[k1 - 1]
    c0 = window[k1]
    c1 = window[k2 - 1]
    d0 = window[k2]
    d1 = window[k3 - 1]
    a0 = window[k3]
    touched[0], touched[1] = a_end, b0
    touched[2], touched[3] = b1, c0
    touched[4], touched[5] = c1, d0
    touched[6], touched[7] = d1, a0
    if has_fixed:
        for e in range(4):
            if fixed[touched[2 * e], touched[2 * e + 1]]:
                return False, 0.0
    removed = c[a_end, b0] + c[b1, c0] + c[c1, d0] + c[d1, a0]
    added = c[a_end, d0] + c[d1, c0] + c[c1, b0] + c[b1, a0]
    q = p
    for i in range(k2, k3):
        tour[q % m] = window[i]
        q += 1
    for i in range(k1, k2):
        tour[q % m] = window[i]
        q += 1
    for i in range(k1):
        tour[q % m] = window[i]
        q += 1
    for i in range(k3):
        v = tour[(p + i) % m]
        pos[v] = (p + i) % m
    return True, added - removed


@njit(cache=True)
def iterated_three_opt(
    c: np.ndarray,
    tour: np.ndarray,
    near: np.ndarray,
    near_len: np.ndarray,
    deep: int,
    fixed: np.ndarray,
    dummy: int,
    free_dummy: bool,
    kick_pos: np.ndarray,
    kick_len: np.ndarray,
) -> np.ndarray:
    """3-opt local search from ``tour``, then one kick per row of ``kick_pos``/``kick_len``.

    Each kick is a local double bridge followed by local search from the 8 touched
    nodes; it is kept when the tour is no longer than before, otherwise undone.
    Returns the final tour (``tour`` is modified in place too).
    """
    m = tour.shape[0]
    has_fixed = bool(fixed.any())
    pos = np.empty(m, dtype=np.int64)
    _set_pos(tour, pos)
    optimise(c, tour, pos, near, near_len, deep, fixed, has_fixed, dummy, free_dummy, tour.copy())
    saved_tour = np.empty(m, dtype=np.int64)
    saved_pos = np.empty(m, dtype=np.int64)
    touched = np.empty(8, dtype=np.int64)
    for r in range(kick_pos.shape[0]):
        saved_tour[:] = tour
        saved_pos[:] = pos
        done, delta = _double_bridge(
            c,
            tour,
            pos,
            fixed,
            has_fixed,
            kick_pos[r],
            kick_len[r, 0],
            kick_len[r, 1],
            kick_len[r, 2],
            touched,
        )
        if not done:
            continue
        gain = optimise(
            c, tour, pos, near, near_len, deep, fixed, has_fixed, dummy, free_dummy, touched
        )
        if gain < delta:  # longer than before the kick: undo
            tour[:] = saved_tour
            pos[:] = saved_pos
    return tour
