"""Robots that finish early take over the slowest robot's work: its last units, or
any of its units at any place in their routes."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from fleet_problems import orchard_units

from orchard.fleet import AisleLayout, AislePoint, WorkUnit
from orchard.fleet.layout import headland_depots
from orchard.fleet.schedule import RouteMemo, conflict_neighbours, unconstrained_finish
from orchard.fleet.waits import (
    Routes,
    Scheduled,
    relocate_units,
    schedule_with_promotion,
    steal_tails,
)
from orchard.fleet.work import UnitArrays


def test_steal_tails_hands_the_last_units_to_the_idle_robot() -> None:
    """Four 100 s units 5 m apart on aisle 0, all on r0; r1 starts at the east end.
    Hand solution: r1 takes t3 then t2 (the tail, one at a time), r0 keeps t0, t1:
    r0 finishes at 1 + 100 + 5 + 100 = 206 s, r1 at 1 + 100 + 5 + 100 = 206 s."""
    layout = AisleLayout(1, 0.0, 3.0, 0.0, 15.0, 2.0)  # headland lines at -1 and 16
    units = [WorkUnit(f"t{i}:south", f"t{i}", 0, 5.0 * i, 100.0) for i in range(4)]
    arrays = UnitArrays.of(units, layout)
    depots = (AislePoint(0, -1.0), AislePoint(0, 16.0))
    near = conflict_neighbours(arrays, 2.0)

    def evaluate(routes: Routes, bound: float) -> Scheduled | None:
        plan = schedule_with_promotion(routes, arrays, depots, layout, 1.0, near)
        return plan if plan.span_s < bound else None

    start = schedule_with_promotion(((0, 1, 2, 3), ()), arrays, depots, layout, 1.0, near)
    assert start.span_s == pytest.approx(1.0 + 400.0 + 15.0)
    best = steal_tails(start, evaluate)
    assert best.routes == ((0, 1), (3, 2))
    assert best.span_s == pytest.approx(206.0)
    assert steal_tails(best, evaluate).routes == best.routes  # nothing left to gain


def test_relocate_units_reaches_the_hand_solved_split() -> None:
    """Units at x = 0, 5, 10, 15 m (100, 40, 40, 100 s), 5 m apart (no conflicts at
    2 m), all on r0 at first; r1 starts at the east end. Hand solution (checked over
    every split and order): r0 does t0, t1 and r1 does t3, t2, both ending at
    1 + 100 + 5 + 40 = 146 s."""
    layout = AisleLayout(1, 0.0, 3.0, 0.0, 15.0, 2.0)  # headland lines at -1 and 16
    service = [100.0, 40.0, 40.0, 100.0]
    units = [WorkUnit(f"t{i}:south", f"t{i}", 0, 5.0 * i, s) for i, s in enumerate(service)]
    arrays = UnitArrays.of(units, layout)
    depots = (AislePoint(0, -1.0), AislePoint(0, 16.0))
    near = conflict_neighbours(arrays, 2.0)

    def evaluate(routes: Routes, bound: float) -> Scheduled | None:
        return schedule_with_promotion(routes, arrays, depots, layout, 1.0, near, bound)

    best_by_hand = min(
        unconstrained_finish((p[:k], p[k:]), arrays, depots, layout, 1.0).max()
        for p in itertools.permutations(range(4))
        for k in range(5)
    )
    assert best_by_hand == pytest.approx(146.0)
    start = evaluate(((0, 1, 2, 3), ()), float("inf"))
    assert start is not None
    best = relocate_units(start, evaluate, budget=100)
    assert best.span_s == pytest.approx(146.0)
    assert sorted(best.routes[0]) == [0, 1] and sorted(best.routes[1]) == [2, 3]
    assert relocate_units(start, evaluate, budget=0) is start  # no budget, no change


def test_schedules_with_a_memo_are_the_schedules_without() -> None:
    """A split's many schedules share one :class:`RouteMemo` (each route's drives and
    stretches): every schedule of a sequence of route sets, each a unit moved from one
    robot to another, is the same as scheduled afresh, array for array."""
    layout, units = orchard_units(2, 12, per_side=2, seed=3)
    arrays = UnitArrays.of(units, layout)
    depots = tuple(headland_depots(layout, 4))
    near = conflict_neighbours(arrays, 2.0)
    memo = RouteMemo(arrays, depots, layout)
    rng = np.random.default_rng(5)
    routes = [list(range(r, len(units), 4)) for r in range(4)]
    for _ in range(12):
        frozen: Routes = tuple(tuple(r) for r in routes)
        fresh = schedule_with_promotion(frozen, arrays, depots, layout, 1.0, near)
        kept = schedule_with_promotion(frozen, arrays, depots, layout, 1.0, near, memo=memo)
        assert fresh is not None and kept is not None
        assert kept.span_s == fresh.span_s and kept.routes == fresh.routes
        for a, b in zip(kept.times, fresh.times, strict=True):
            assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
        src, dst = rng.choice(4, size=2, replace=False)
        if routes[src]:
            unit = routes[src].pop(int(rng.integers(len(routes[src]))))
            routes[dst].insert(int(rng.integers(len(routes[dst]) + 1)), unit)
    drives = memo.drives_m(0, routes[0])
    assert not drives.flags.writeable  # shared by every schedule of that route
