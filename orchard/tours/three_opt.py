"""Sequential 3-opt moves (Lin-Kernighan steps of depth <= 3) found from one node.

From ``t1`` and a tour neighbour ``t2`` the search removes ``(t1, t2)``, adds ``(t2, t3)``
for ``t3`` among ``t2``'s candidate neighbours, removes ``(t3, t4)`` with ``t4`` either
tour neighbour of ``t3``, and then either closes with ``(t4, t1)`` (a 2-opt move, only
valid for one choice of ``t4``) or continues: adds ``(t4, t5)``, removes ``(t5, t6)`` and
closes with ``(t6, t1)``. The partial gain must stay positive at every step (the
Lin-Kernighan gain criterion), which with sorted neighbour lists prunes most candidates.

Orientation: ``forward=True`` walks ``succ`` from ``t1`` to ``t2``; the reverse search is
the same with ``succ`` and ``pred`` swapped.
"""

from __future__ import annotations

from collections.abc import Callable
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
    c, tour, pos, nb, fixed = search.cost, search.tour, search.pos, search.neighbours, search.fixed
    m = len(tour)
    deep = DEEP_NEIGHBOURS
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
        row2 = c[t2]
        for t3 in nb[t2]:
            d23 = row2[t3]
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
                for t5 in nb[t4][:deep]:
                    d45 = row4[t5]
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
    """Rebuild the tour for ``move`` (from :func:`best_three_opt`); return touched nodes."""
    kind, fw, nodes = move
    walk = _walker(search, fw)
    if kind == "2":
        t1, t2, t3, t4 = nodes
        search.set_tour([t1, *walk(t2, t4)[::-1], *walk(t3, t1)[:-1]])
        return list(nodes)
    t1, t2, t3, t4, t5, t6 = nodes
    if kind == "3a":
        first = [t1, *walk(t2, t4)[::-1], *walk(t3, t1)[:-1]]
        k5 = first.index(t5)  # t6 sits at k5 - 1 in the intermediate tour
        new = [t1, *first[1:k5][::-1], *first[k5:]]
    else:
        body = walk(t4, t1)
        if _next(search, t5, fw) == t6:
            new = [*body, *walk(t6, t3), *walk(t2, t5)]
        else:
            new = [*body, *walk(t2, t6)[::-1], *walk(t5, t3)[::-1]]
    search.set_tour(new)
    return list(nodes)


def _next(search: CycleSearch, v: int, fw: bool) -> int:
    return search.succ(v) if fw else search.pred(v)


def _walker(search: CycleSearch, fw: bool) -> Callable[[int, int], list[int]]:
    tour, pos = search.tour, search.pos

    def walk(a: int, b: int) -> list[int]:
        """Nodes from ``a`` to ``b`` inclusive, following the orientation."""
        i, j = pos[a], pos[b]
        if fw:
            return tour[i : j + 1] if i <= j else tour[i:] + tour[: j + 1]
        return walk_back(i, j)

    def walk_back(i: int, j: int) -> list[int]:
        seg = tour[j : i + 1] if j <= i else tour[j:] + tour[: i + 1]
        return seg[::-1]

    return walk
