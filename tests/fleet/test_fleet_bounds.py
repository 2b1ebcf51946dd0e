"""The certified makespan bound with the safety rules: each term hand-checked."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.fleet import AisleLayout, WorkUnit, headland_depots, split_work
from orchard.fleet.bounds import (
    alone_units,
    clique_partition,
    clique_work_bound,
    fleet_lower_bound,
    makespan_lower_bound,
)
from orchard.fleet.schedule import conflict_neighbours
from orchard.fleet.work import UnitArrays

# One row, trees at x = 0, 1.5, 3, 4.5; headland lines at x = -1 and 5.5.
ROW = AisleLayout(
    n_rows=1, row0_y_m=0.0, row_spacing_m=3.0, x_west_m=0.0, x_east_m=4.5, headland_m=2.0
)


def row_units(service_s: float = 100.0) -> list[WorkUnit]:
    return [
        WorkUnit(f"t{i}:{side}", f"t{i}", aisle, 1.5 * i, service_s)
        for i in range(4)
        for side, aisle in (("south", 0), ("north", 1))
    ]


def test_clique_work_bound_hand_checked() -> None:
    # p = 1: 5; p = 2: 8 / 2; p = 3: 10 / 2 (two robots) -> 5
    assert clique_work_bound(np.array([3.0, 5.0, 2.0]), 2) == pytest.approx(5.0)
    assert clique_work_bound(np.array([3.0, 5.0, 2.0]), 1) == pytest.approx(10.0)
    assert clique_work_bound(np.array([3.0, 5.0, 2.0]), 3) == pytest.approx(5.0)
    assert clique_work_bound(np.zeros(0), 2) == 0.0


def test_clique_partition_follows_the_conflicts() -> None:
    # Safety distance 2 m: neighbours 1.5 m apart in an aisle conflict, 3 m apart not;
    # the sides of one tree always conflict.
    arrays = UnitArrays.of(row_units(), ROW)
    near = conflict_neighbours(arrays, 2.0)
    south = np.array([0, 2, 4, 6])  # t0..t3 south, west to east
    cliques = clique_partition(south, near)
    assert [c.tolist() for c in cliques] == [[0, 2], [4, 6]]
    tree = clique_partition(np.array([0, 1, 2]), near)  # t0 south, t0 north, t1 south
    assert [c.tolist() for c in tree] == [[0, 1], [2]]


def test_every_conflict_in_one_clique_makes_the_work_sequential() -> None:
    """A safety distance longer than the row: no two units at once, whatever the fleet."""
    units = row_units()
    depots = headland_depots(ROW, 2)
    bound = fleet_lower_bound(units, depots, ROW, 1.0, safety_distance_m=10.0)
    # first arrival 1 m from the nearest depot, then 8 units of 100 s one after another
    assert bound.conflict_s == pytest.approx(801.0)
    assert bound.old_s == pytest.approx(makespan_lower_bound(units, depots, ROW, 1.0))
    assert bound.old_s < 500.0
    assert bound.value_s == pytest.approx(801.0)
    plan = split_work(units, depots, ROW, 1.0, safety_distance_m=10.0)
    assert plan.makespan_s >= bound.value_s - 1e-9


def test_tree_term_and_work_term_hand_checked() -> None:
    units = row_units()
    units[0] = WorkUnit("t0:south", "t0", 0, 0.0, 500.0)
    depots = headland_depots(ROW, 4)
    bound = fleet_lower_bound(units, depots, ROW, 1.0, safety_distance_m=1.0)
    assert bound.tree_s == pytest.approx(1.0 + 500.0 + 100.0)  # t0's two sides in turn
    assert bound.work_s == pytest.approx(1.0 + 1200.0 / 4)
    assert bound.one_unit_s == pytest.approx(501.0)
    assert bound.value_s == pytest.approx(601.0)


def test_a_unit_in_conflict_with_all_others_runs_alone_hand_checked() -> None:
    """Trees at x = 0 and 3 (apart at 2 m) and one at 1.5 between them, close to both.
    The greedy cliques {t0, t1} and {t2} give max(300, 600 / 2) = 300 s; but t1 runs
    while neither of the others does, and they can at best run side by side: 100 s
    alone, then 300 s, after the first arrival 1 m from the depot."""
    units = [
        WorkUnit("t0:south", "t0", 0, 0.0, 200.0),
        WorkUnit("t1:south", "t1", 0, 1.5, 100.0),
        WorkUnit("t2:south", "t2", 0, 3.0, 300.0),
    ]
    depots = headland_depots(ROW, 2)
    near = conflict_neighbours(UnitArrays.of(units, ROW), 2.0)
    np.testing.assert_array_equal(alone_units(np.arange(3), near), [False, True, False])
    bound = fleet_lower_bound(units, depots, ROW, 1.0, safety_distance_m=2.0)
    assert bound.conflict_s == pytest.approx(1.0 + 100.0 + 300.0)
    plan = split_work(units, depots, ROW, 1.0, safety_distance_m=2.0)
    assert plan.makespan_s >= bound.value_s - 1e-9
