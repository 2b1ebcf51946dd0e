"""Multi-robot split: invariants, bounds, serpentines, determinism."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from fleet_problems import orchard_units

from orchard.errors import InputError
from orchard.fleet import (
    AisleLayout,
    AislePoint,
    FleetPlan,
    WorkUnit,
    find_conflicts,
    headland_depots,
    makespan_lower_bound,
    split_work,
)
from orchard.fleet.layout import arm_face
from orchard.fleet.schedule import unconstrained_finish
from orchard.fleet.work import UnitArrays


def _assert_valid(
    plan: FleetPlan, units: list[WorkUnit], depots: tuple[AislePoint, ...], layout: AisleLayout
) -> None:
    assert len(plan.routes) == len(depots)
    done = sorted(u for route in plan.routes for u in route)
    assert done == list(range(len(units)))  # every unit exactly once
    assert plan.makespan_s == pytest.approx(plan.finish_s.max())
    assert plan.lower_bound_s <= plan.makespan_s + 1e-9
    assert plan.efficiency == pytest.approx(plan.lower_bound_s / plan.makespan_s)
    arrays = UnitArrays.of(units, layout)
    raw = unconstrained_finish(plan.routes, arrays, depots, layout, 1.0)
    assert (plan.finish_s >= raw - 1e-9).all()  # waits only add
    for tl, route in zip(plan.timelines, plan.routes, strict=True):
        assert tuple(s.unit for s in tl.steps) == route
        assert tl.finish_s == pytest.approx(plan.finish_s[tl.robot])
        t = 0.0
        for s in tl.steps:
            assert t <= s.drive_start_s <= s.drive_end_s <= s.work_start_s <= s.work_end_s
            assert s.work_end_s - s.work_start_s == pytest.approx(units[s.unit].service_s)
            assert s.drive_end_s - s.drive_start_s == pytest.approx(s.drive_m)
            t = s.work_end_s


def _is_serpentine(route: tuple[int, ...], units: list[WorkUnit]) -> bool:
    aisles = [units[u].aisle for u in route]
    if aisles != sorted(aisles) and aisles != sorted(aisles, reverse=True):
        return False
    directions = []
    for a in dict.fromkeys(aisles):
        xs = [units[u].x_m for u in route if units[u].aisle == a]
        if xs == sorted(xs):
            directions.append(1)
        elif xs == sorted(xs, reverse=True):
            directions.append(-1)
        else:
            return False
    return all(d1 != d2 for d1, d2 in zip(directions, directions[1:], strict=False))


@pytest.mark.parametrize("m", [2, 4, 8])
def test_symmetric_problem_is_near_the_lower_bound(m: int) -> None:
    layout, units = orchard_units(8, 30, service=None)
    depots = headland_depots(layout, m)
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0)
    _assert_valid(plan, units, depots, layout)
    assert plan.makespan_s <= 1.03 * plan.lower_bound_s
    assert find_conflicts(plan.timelines, 2.0) == []


@pytest.mark.parametrize(("m", "seed"), [(3, 0), (4, 1), (6, 2)])
def test_random_problem_invariants(m: int, seed: int) -> None:
    layout, units = orchard_units(5, 20, per_side=2, seed=seed)
    depots = headland_depots(layout, m)
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0, seed=seed)
    _assert_valid(plan, units, depots, layout)
    assert plan.efficiency > 0.9
    assert find_conflicts(plan.timelines, 2.0) == []


def test_one_robot_drives_a_single_serpentine() -> None:
    layout, units = orchard_units(4, 12, seed=5)
    depots = headland_depots(layout, 1)
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0)
    _assert_valid(plan, units, depots, layout)
    assert _is_serpentine(plan.routes[0], units)
    assert plan.timelines[0].wait_s == 0.0
    # Starting at the west end of aisle 0: the first aisle runs west to east.
    assert units[plan.routes[0][0]].aisle == 0
    total = sum(u.service_s for u in units)
    assert plan.makespan_s == pytest.approx(total + plan.timelines[0].drive_m)


def test_more_robots_than_units() -> None:
    layout, units = orchard_units(2, 1, seed=1)  # 4 units
    depots = headland_depots(layout, 6)
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0)
    _assert_valid(plan, units, depots, layout)
    idle = [r for r, route in enumerate(plan.routes) if not route]
    assert len(idle) >= 2
    assert all(plan.finish_s[r] == 0.0 for r in idle)


def test_no_units() -> None:
    layout, _ = orchard_units(2, 3)
    plan = split_work([], headland_depots(layout, 2), layout, 1.0, safety_distance_m=2.0)
    assert plan.routes == ((), ()) and plan.makespan_s == 0.0 and plan.efficiency == 1.0


def test_two_units_two_robots_hand_solved() -> None:
    layout = AisleLayout(1, 0.0, 4.0, 0.0, 10.0, 4.0)  # aisles at y = -2 and 2
    units = [WorkUnit("a", "t0", 0, 1.0, 50.0), WorkUnit("b", "t9", 1, 9.0, 30.0)]
    depots = (AislePoint(0, -2.0), AislePoint(1, 12.0))
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0)
    assert plan.routes == ((0,), (1,))
    np.testing.assert_allclose(plan.finish_s, [3.0 + 50.0, 3.0 + 30.0])
    assert plan.lower_bound_s == pytest.approx(53.0)  # unit a from its nearest depot
    assert plan.efficiency == pytest.approx(1.0)


def test_lower_bound_terms_hand_solved() -> None:
    layout = AisleLayout(1, 0.0, 4.0, 0.0, 10.0, 4.0)
    units = [WorkUnit(f"u{i}", f"t{i}", 0, float(i), 10.0) for i in range(5)]  # 1 m apart
    arrays = UnitArrays.of(units, layout)
    one = (AislePoint(0, -2.0),)
    # One robot: 50 s service + every unit is entered from at least 1 m away.
    assert makespan_lower_bound(arrays, one, layout, 1.0) == pytest.approx(50.0 + 5.0)
    assert makespan_lower_bound(units, one, layout, 1.0) == pytest.approx(50.0 + 5.0)
    two = (AislePoint(0, -2.0), AislePoint(0, 12.0))
    assert makespan_lower_bound(arrays, two, layout, 1.0) == pytest.approx((50.0 + 5.0) / 2)
    # Slowly: u4 is 6 m from the nearer depot, 10 s + 6 m / 0.05 m/s beats (50 + 100) / 2.
    slow = makespan_lower_bound(arrays, two, layout, 0.05)
    assert slow == pytest.approx(10.0 + 120.0)


def test_same_seed_same_plan_and_seeds_stay_valid() -> None:
    layout, units = orchard_units(4, 15, per_side=2, seed=7)
    depots = headland_depots(layout, 4)
    a = split_work(units, depots, layout, 1.0, safety_distance_m=2.0, seed=3)
    b = split_work(units, depots, layout, 1.0, safety_distance_m=2.0, seed=3)
    assert a.routes == b.routes
    assert a.timelines == b.timelines
    assert a.finish_s.tobytes() == b.finish_s.tobytes()
    c = split_work(units, depots, layout, 1.0, safety_distance_m=2.0, seed=4)
    _assert_valid(c, units, depots, layout)


def test_bad_inputs() -> None:
    layout, units = orchard_units(2, 3)
    depots = headland_depots(layout, 2)
    with pytest.raises(InputError, match="at least one robot"):
        split_work(units, (), layout, 1.0, safety_distance_m=2.0)
    with pytest.raises(InputError, match="drive_speed_m_s must be > 0"):
        split_work(units, depots, layout, 0.0, safety_distance_m=2.0)
    with pytest.raises(InputError, match="unique"):
        split_work(units + units[:1], depots, layout, 1.0, safety_distance_m=2.0)
    with pytest.raises(InputError, match="aisle must be in"):
        split_work([WorkUnit("x", "t", 7, 1.0, 1.0)], depots, layout, 1.0, safety_distance_m=2.0)
    with pytest.raises(InputError, match="service_s must be >= 0"):
        WorkUnit("x", "t", 0, 1.0, -1.0)


def test_a_robot_that_starts_late_hand_solved() -> None:
    """Robot 1 may leave its depot only at 20 s: its unit starts 20 s later; with a long
    delay both units go to robot 0 (3 + 50 + 18 m to unit b + 30 = 101 s)."""
    layout = AisleLayout(1, 0.0, 4.0, 0.0, 10.0, 4.0)
    units = [WorkUnit("a", "t0", 0, 1.0, 50.0), WorkUnit("b", "t9", 1, 9.0, 30.0)]
    depots = (AislePoint(0, -2.0), AislePoint(1, 12.0, ready_s=20.0))
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0)
    assert plan.routes == ((0,), (1,))
    np.testing.assert_allclose(plan.finish_s, [3.0 + 50.0, 20.0 + 3.0 + 30.0])
    step = plan.timelines[1].steps[0]
    assert step.drive_start_s == pytest.approx(20.0)
    assert step.work_start_s == pytest.approx(23.0)
    later = (AislePoint(0, -2.0), AislePoint(1, 12.0, ready_s=1000.0))
    plan = split_work(units, later, layout, 1.0, safety_distance_m=2.0)
    assert plan.routes == ((0, 1), ())
    np.testing.assert_allclose(plan.finish_s, [101.0, 0.0])
    with pytest.raises(InputError, match="ready_s"):
        split_work(units, (AislePoint(0, -2.0, ready_s=-1.0),), layout, 1.0, safety_distance_m=2.0)


def test_two_robots_on_one_row_of_four_trees_hand_checked() -> None:
    """Both robots work from the start, on opposite aisles, never on one tree at once.

    Trees 1.5 m apart at x = 0..4.5, 100 s a side, 1 m/s, safety distance 1 m (so only
    the two sides of one tree conflict). r0 starts at the west end of aisle 0 (1 m
    from t0), r1 at the east end of aisle 1 (1 m from t3). Hand schedule: r0 works
    t0..t3 south in [1, 101], [102.5, 202.5], [204, 304], [305.5, 405.5]; r1 works
    t3..t0 north in the same intervals. At any moment they are at two different
    trees; the makespan 405.5 s equals the lower bound (1 m + 4 x 100 s + 3 x 1.5 m).
    """
    layout = AisleLayout(
        n_rows=1, row0_y_m=0.0, row_spacing_m=3.0, x_west_m=0.0, x_east_m=4.5, headland_m=2.0
    )
    units = [
        WorkUnit(f"t{i}:{side}", f"t{i}", aisle, 1.5 * i, 100.0)
        for i in range(4)
        for side, aisle in (("south", 0), ("north", 1))
    ]
    depots = headland_depots(layout, 2)
    assert depots == (AislePoint(0, -1.0), AislePoint(1, 5.5))
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=1.0)
    slots = [(1.0, 101.0), (102.5, 202.5), (204.0, 304.0), (305.5, 405.5)]
    r0, r1 = plan.timelines
    assert [s.unit_id for s in r0.steps] == ["t0:south", "t1:south", "t2:south", "t3:south"]
    assert [s.unit_id for s in r1.steps] == ["t3:north", "t2:north", "t1:north", "t0:north"]
    for tl in (r0, r1):
        got = [t for s in tl.steps for t in (s.work_start_s, s.work_end_s)]
        assert got == pytest.approx([t for slot in slots for t in slot])
        assert tl.wait_s == pytest.approx(0.0)
    for a, b in zip(r0.steps, r1.steps, strict=True):
        assert a.tree != b.tree  # same slot, different trees
    assert plan.makespan_s == pytest.approx(405.5)
    assert plan.makespan_s == pytest.approx(plan.lower_bound_s)
    assert find_conflicts(plan.timelines, 1.0) == []


def test_row_blocks_hand_checked() -> None:
    """Two rows of four trees, two blocks per row: per block the south side west to
    east, then the north side back (or again eastward); staggered odd blocks start
    north; mirrored odd rows run east to west."""
    from orchard.fleet.split import row_blocks, unit_rows

    layout = AisleLayout(2, 0.0, 3.0, 0.0, 3.0, 2.0)
    units = [
        WorkUnit(f"r{r}t{i}:{side}", f"r{r}t{i}", r + (side == "north"), float(i), 10.0)
        for r in range(2)
        for i in range(4)
        for side in ("south", "north")
    ]
    arrays = UnitArrays.of(units, layout)
    rows = np.array([int(u.id[1]) for u in units])
    # no shoulder points: a unit counts in the row north of its aisle (the last row
    # for the northmost aisle)
    assert unit_rows(arrays, layout).tolist() == [0, 1] * 4 + [1, 1] * 4

    def ids(order: np.ndarray) -> list[str]:
        return [units[i].id.replace("south", "s").replace("north", "n") for i in order]

    row0 = ["r0t0:s", "r0t1:s", "r0t1:n", "r0t0:n", "r0t2:s", "r0t3:s", "r0t3:n", "r0t2:n"]
    assert ids(row_blocks(arrays, rows, 2))[:8] == row0
    onward = ids(row_blocks(arrays, rows, 2, back=(False, False)))[:8]
    assert onward == [
        "r0t0:s",
        "r0t1:s",
        "r0t0:n",
        "r0t1:n",
        "r0t2:s",
        "r0t3:s",
        "r0t2:n",
        "r0t3:n",
    ]
    staggered = ids(row_blocks(arrays, rows, 2, stagger=True))[:8]
    assert staggered[4:] == ["r0t3:n", "r0t2:n", "r0t2:s", "r0t3:s"]
    mirrored = ids(row_blocks(arrays, rows, 2, mirror_odd_rows=True))[8:]
    assert mirrored == [
        "r1t3:s",
        "r1t2:s",
        "r1t2:n",
        "r1t3:n",
        "r1t1:s",
        "r1t0:s",
        "r1t0:n",
        "r1t1:n",
    ]


@pytest.mark.parametrize("arm", ["both", "left", "right"])
def test_a_one_sided_arm_turns_in_a_headland_hand_checked(arm: str) -> None:
    # Two rows, one tree each at x = 5 (headland lines at -1 and 11), 100 s per side.
    # Aisle 1 holds row 0's north side and row 1's south side at the same spot: an arm
    # on both sides works them one after the other without driving; a one-sided arm
    # must face west for one and east for the other, so it drives out to a headland
    # and back (12 m) between them.
    layout = AisleLayout(2, 0.0, 3.5, 0.0, 10.0, 2.0)
    sides = [(0, "south"), (0, "north"), (1, "south"), (1, "north")]
    units = [
        WorkUnit(
            f"r{r}:{side}",
            f"r{r}",
            layout.side_aisle(r, side),
            5.0,
            100.0,
            face=arm_face(arm, side),
        )
        for r, side in sides
    ]
    depots = headland_depots(layout, 1)  # aisle 0, west line
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0)
    # Depot -> r0 south 6 m; to aisle 1 via a headland 6 + 3.5 + 6; (turn 12 m); to
    # aisle 2 15.5 m. Every other order drives more (checked over all 24).
    drive_m = 6.0 + 15.5 + (0.0 if arm == "both" else 12.0) + 15.5
    arrays = UnitArrays.of(units, layout)
    best = min(
        unconstrained_finish([list(p)], arrays, depots, layout, 1.0)[0]
        for p in itertools.permutations(range(4))
    )
    assert best == pytest.approx(400.0 + drive_m)
    assert plan.makespan_s == pytest.approx(400.0 + drive_m)
    # The bound's entering drives (from the nearest other unit or the depot) see the
    # heading too: with both sides the two units of aisle 1 enter from each other
    # (0 m); with one they cannot, and the depot is nearer (3.5 + 6 m) than the turn.
    # The others: 6 m from the depot, 13 m (aisle 2 from the depot).
    entering_m = 6.0 + 13.0 + (0.0 if arm == "both" else 2 * 9.5)
    assert makespan_lower_bound(units, depots, layout, 1.0) == pytest.approx(400.0 + entering_m)
    assert plan.lower_bound_s <= plan.makespan_s


def test_faces_are_checked() -> None:
    layout = AisleLayout(1, 0.0, 3.5, 0.0, 4.0, 2.0)
    with pytest.raises(InputError, match="face"):
        WorkUnit("t0:south", "t0", 0, 1.0, 10.0, face=2)
    mixed = [
        WorkUnit("t0:south", "t0", 0, 1.0, 10.0, face=1),
        WorkUnit("t0:north", "t0", 1, 1.0, 10.0),
    ]
    with pytest.raises(InputError, match="all faced"):
        UnitArrays.of(mixed, layout)
