"""Obstacle-aware tours by lazy edge evaluation.

Straight-line costs are a lower bound of real (collision-free) costs. Solve with the
bounds, evaluate the real cost of every tour edge not yet evaluated, write it into the
matrix, re-solve; stop when the tour uses evaluated edges only. Then every edge of the
tour carries its real cost, and when the last solve was exact the tour is optimal for
the real costs too (any other tour costs at least its bound-or-real length). Each pair
is evaluated at most once, usually only a small fraction of the ``n (n - 1) / 2`` pairs.

The module knows nothing about collisions: ``real_cost(i, j)`` (``i < j``) is any
callable returning a cost >= 0; ``math.inf`` marks an infeasible pair, stored in the
matrix as a large finite penalty (re-computed each round from the largest finite cost,
so it always dominates every feasible tour).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from orchard.errors import InputError, PlanningError
from orchard.tours.tour import Tour, solve_tour, tour_length

PENALTY_FACTOR = 1e3
"""An infeasible pair costs ``PENALTY_FACTOR * n * (largest finite cost) + 1``."""


@dataclass(frozen=True, eq=False)
class LazyTour:
    """Result of :func:`lazy_tour`.

    ``tour``: final tour; every edge it uses has its real cost. ``dist``: the matrix with
    real costs where checked, straight-line bounds elsewhere, and the penalty at
    infeasible pairs. ``checked``: pairs ``(i, j)``, ``i < j``, whose real cost was
    evaluated. ``rounds``: number of solves. ``infeasible``: checked pairs whose real
    cost was ``math.inf``.
    """

    tour: Tour
    dist: np.ndarray
    checked: frozenset[tuple[int, int]]
    rounds: int
    infeasible: frozenset[tuple[int, int]]


def lazy_tour(
    straight: np.ndarray,
    real_cost: Callable[[int, int], float],
    *,
    start: int | None = None,
    end: int | None = None,
    closed: bool = False,
    seed: int = 0,
    max_rounds: int = 50,
    effort: int | None = None,
) -> LazyTour:
    """Tour on real costs, evaluating ``real_cost`` only on edges a tour wants to use.

    ``straight`` must be a valid :func:`solve_tour` matrix of lower bounds. After
    ``max_rounds`` solves the current tour's unchecked edges are evaluated and that tour
    is returned as it is (not re-solved). ``tour.proved_optimal`` is True only when the
    last solve was exact, needed no new evaluation and no real cost fell below its bound.
    Raises PlanningError when the final tour needs an infeasible edge.
    """
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, int) or max_rounds < 1:
        raise InputError(f"max_rounds must be an integer >= 1, got {max_rounds!r}")
    dist = np.array(straight, dtype=np.float64)
    n = dist.shape[0] if dist.ndim == 2 else 0
    checked: set[tuple[int, int]] = set()
    infeasible: set[tuple[int, int]] = set()
    below_bound = False
    rounds = 0
    while True:
        rounds += 1
        # The first solve validates dist, start, end, closed before any evaluation.
        tour = solve_tour(dist, start=start, end=end, closed=closed, seed=seed, effort=effort)
        todo = [e for e in _edges(tour.order, closed) if e not in checked]
        for i, j in todo:
            cost = _evaluate(real_cost, i, j)
            below_bound |= cost < dist[i, j] * (1.0 - 1e-9)
            checked.add((i, j))
            dist[i, j] = dist[j, i] = cost
            if math.isinf(cost):
                infeasible.add((i, j))
        _refresh_penalties(dist, infeasible)
        if not todo or rounds >= max_rounds:
            break
    bad = [e for e in _edges(tour.order, closed) if e in infeasible]
    if bad:
        i, j = bad[0]
        raise PlanningError(
            f"no feasible tour found: it needs the infeasible edge ({i}, {j}) "
            f"after {rounds} rounds and {len(checked)} of {n * (n - 1) // 2} pairs checked"
        )
    final = Tour(
        order=tour.order,
        length=tour_length(dist, tour.order, closed=closed),
        proved_optimal=tour.proved_optimal and not todo and not below_bound,
    )
    return LazyTour(
        tour=final,
        dist=dist,
        checked=frozenset(checked),
        rounds=rounds,
        infeasible=frozenset(infeasible),
    )


def _evaluate(real_cost: Callable[[int, int], float], i: int, j: int) -> float:
    cost = float(real_cost(i, j))
    if math.isnan(cost) or cost < 0.0:
        raise InputError(f"real_cost({i}, {j}) must be >= 0 or math.inf, got {cost}")
    return cost


def _refresh_penalties(dist: np.ndarray, infeasible: set[tuple[int, int]]) -> None:
    """Set every infeasible pair to a penalty above any tour of feasible pairs."""
    if not infeasible:
        return
    mask = np.zeros(dist.shape, dtype=bool)
    rows, cols = zip(*infeasible, strict=True)
    mask[rows, cols] = mask[cols, rows] = True
    mask |= ~np.isfinite(dist)
    largest = float(dist[~mask].max(initial=0.0))
    penalty = PENALTY_FACTOR * dist.shape[0] * largest + 1.0
    for i, j in infeasible:
        dist[i, j] = dist[j, i] = penalty


def _edges(order: np.ndarray, closed: bool) -> list[tuple[int, int]]:
    seq = order.tolist()
    pairs = list(zip(seq[:-1], seq[1:], strict=True))
    if closed and len(seq) > 2:
        pairs.append((seq[-1], seq[0]))
    return [(min(a, b), max(a, b)) for a, b in pairs]
