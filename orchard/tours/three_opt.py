"""Sequential 3-opt moves (Lin-Kernighan steps of depth <= 3) found from one node.

From ``t1`` and a tour neighbour ``t2`` the search removes ``(t1, t2)``, adds ``(t2, t3)``
for ``t3`` among ``t2``'s candidate neighbours, removes ``(t3, t4)`` with ``t4`` either
tour neighbour of ``t3``, and then either closes with ``(t4, t1)`` (a 2-opt move, only
valid for one choice of ``t4``) or continues: adds ``(t4, t5)``, removes ``(t5, t6)`` and
closes with ``(t6, t1)``. The partial gain must stay positive at every step (the
Lin-Kernighan gain criterion), which with sorted neighbour lists prunes most candidates.
Every Or-opt move (a segment of any length re-inserted elsewhere, either orientation)
is such a sequential 3-opt move, so this neighbourhood contains 2-opt and Or-opt
(subject to the candidate lists). Case "3a" continues from a valid 2-opt (``t4 =
pred(t3)``), case "3b" from ``t4 = succ(t3)`` (pure segment moves).
Moves are carried out as 1-3 array flips (:meth:`CycleSearch.two_opt_move`).

Orientation: ``forward=True`` walks ``succ`` from ``t1`` to ``t2``; the reverse search is
the same with ``succ`` and ``pred`` swapped.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from orchard.tours.local_search import CycleSearch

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
