"""Safety: the independent conflict checker and the wait-inserting scheduler."""

from __future__ import annotations

import numpy as np
import pytest
from fleet_problems import orchard_units

from orchard.errors import InputError
from orchard.fleet import (
    AisleLayout,
    AislePoint,
    Step,
    Timeline,
    WorkUnit,
    drive_path,
    find_conflicts,
    headland_depots,
    schedule_routes,
    split_work,
)

LAYOUT = AisleLayout(2, 0.0, 3.5, 0.0, 20.0, 6.0)  # aisles at y = -1.75, 1.75, 5.25


def _step(unit: int, tree: str, x: float, y: float, t0: float, t1: float) -> Step:
    return Step(unit, f"u{unit}", tree, (x, y), t0, t0, t0, t1, 0.0)


def _timeline(robot: int, *steps: Step) -> Timeline:
    return Timeline(robot, AislePoint(0, LAYOUT.west_x_m), tuple(steps))


def test_two_robots_on_one_tree_at_once_are_caught() -> None:
    a = _timeline(0, _step(0, "t5", 5.0, -1.75, 10.0, 70.0))
    b = _timeline(1, _step(1, "t5", 5.3, -1.75, 50.0, 90.0))
    (conflict,) = find_conflicts([a, b], 2.0)
    assert (conflict.robot_a, conflict.robot_b) == (0, 1)
    assert conflict.distance_m == pytest.approx(0.3)
    assert (conflict.start_s, conflict.end_s) == (50.0, 70.0)


def test_both_sides_of_a_tree_conflict_although_far_apart() -> None:
    south = _timeline(0, _step(0, "r0t5", 5.0, -1.75, 0.0, 60.0))
    north = _timeline(1, _step(1, "r0t5", 5.0, 1.75, 30.0, 90.0))
    (conflict,) = find_conflicts([south, north], 2.0)
    assert conflict.same_tree and conflict.distance_m == pytest.approx(3.5)
    other_tree = _timeline(1, _step(1, "r0t6", 6.0, 1.75, 30.0, 90.0))
    assert find_conflicts([south, other_tree], 2.0) == []


def test_no_conflict_when_apart_in_time_or_space() -> None:
    a = _timeline(0, _step(0, "t5", 5.0, -1.75, 0.0, 60.0))
    touching = _timeline(1, _step(1, "t5", 5.0, -1.75, 60.0, 90.0))  # arrives as a leaves
    far = _timeline(1, _step(1, "t9", 7.5, -1.75, 0.0, 90.0))
    assert find_conflicts([a, touching], 2.0) == []
    assert find_conflicts([a, far], 2.0) == []
    assert len(find_conflicts([a, far], 3.0)) == 1
    same_robot = _timeline(
        0, _step(0, "t5", 5.0, -1.75, 0.0, 60.0), _step(1, "t5", 5.1, -1.75, 60.0, 70.0)
    )
    assert find_conflicts([same_robot], 2.0) == []


def test_standing_while_waiting_counts() -> None:
    # Robot 0 works until 60 but stays until its next drive at 200.
    a = _timeline(
        0,
        _step(0, "t5", 5.0, -1.75, 0.0, 60.0),
        Step(1, "u1", "t15", (15.0, -1.75), 200.0, 210.0, 210.0, 250.0, 10.0),
    )
    b = _timeline(1, _step(2, "t6", 6.0, -1.75, 100.0, 150.0))
    (conflict,) = find_conflicts([a, b], 2.0)
    assert (conflict.start_s, conflict.end_s) == (100.0, 150.0)


def _clash_problem() -> tuple[list[WorkUnit], list[tuple[int, ...]], list[AislePoint]]:
    """Two robots sent along the same trees at the same pace, from both ends."""
    units = [WorkUnit(f"s{t}", f"t{t}", 0, float(t), 30.0) for t in range(0, 21, 2)]
    units += [WorkUnit(f"n{t}", f"t{t}", 1, float(t), 30.0) for t in range(0, 21, 2)]
    south = tuple(range(11))
    north = tuple(range(11, 22))
    depots = [AislePoint(0, LAYOUT.west_x_m), AislePoint(1, LAYOUT.west_x_m)]
    return units, [south, north], depots


def _without_waits(
    robot: int, route: tuple[int, ...], units: list[WorkUnit], depot: AislePoint
) -> Timeline:
    """The route timed back to back, ignoring other robots."""
    steps, t, here = [], 0.0, depot
    for u in route:
        there = AislePoint(units[u].aisle, units[u].x_m)
        _, length = drive_path(LAYOUT, here, there)
        end = t + length + units[u].service_s
        xy = (there.x_m, float(LAYOUT.aisle_y(there.aisle)))
        steps.append(
            Step(u, units[u].id, units[u].tree, xy, t, t + length, t + length, end, length)
        )
        t, here = end, there
    return Timeline(robot, depot, tuple(steps))


def test_schedule_removes_conflicts() -> None:
    units, routes, depots = _clash_problem()
    naive = [_without_waits(r, routes[r], units, depots[r]) for r in range(2)]
    caught = find_conflicts(naive, 0.0)
    assert caught and all(c.same_tree for c in caught)  # sides 3.5 m apart, same trees
    timed = schedule_routes(
        routes, units, depots, LAYOUT, 1.0, safety_distance_m=0.0, priority=[0, 1]
    )
    assert find_conflicts(timed, 0.0) == []
    assert timed[0] == naive[0] and timed[1].wait_s > 0  # robot 0 goes first, never waits
    wide = schedule_routes(routes, units, depots, LAYOUT, 1.0, safety_distance_m=4.0)
    assert find_conflicts(wide, 4.0) == []


def test_no_conflicts_means_no_waits() -> None:
    units = [WorkUnit("a", "t0", 0, 0.0, 30.0), WorkUnit("b", "t20", 2, 20.0, 30.0)]
    depots = [AislePoint(0, LAYOUT.west_x_m), AislePoint(2, LAYOUT.east_x_m)]
    timed = schedule_routes([(0,), (1,)], units, depots, LAYOUT, 1.0, safety_distance_m=2.0)
    assert [t.wait_s for t in timed] == [0.0, 0.0]
    assert [t.finish_s for t in timed] == [33.0, 33.0]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_scheduler_agrees_with_checker_on_random_routes(seed: int) -> None:
    layout, units = orchard_units(3, 8, per_side=2, seed=seed)
    rng = np.random.default_rng(seed)
    owner = rng.integers(0, 4, len(units))
    routes = [tuple(int(u) for u in rng.permutation(np.flatnonzero(owner == r))) for r in range(4)]
    depots = [AislePoint(int(a), layout.west_x_m) for a in (0, 1, 2, 3)]
    for safety in (0.0, 2.0, 5.0):
        timed = schedule_routes(routes, units, depots, layout, 1.0, safety_distance_m=safety)
        assert find_conflicts(timed, safety) == []
        for tl, route in zip(timed, routes, strict=True):
            assert tuple(s.unit for s in tl.steps) == route


def test_schedule_input_errors() -> None:
    units, routes, depots = _clash_problem()
    with pytest.raises(InputError, match="more than one route"):
        schedule_routes([routes[0], routes[0]], units, depots, LAYOUT, 1.0, safety_distance_m=2.0)
    with pytest.raises(InputError, match="routes for"):
        schedule_routes(routes, units, depots[:1], LAYOUT, 1.0, safety_distance_m=2.0)
    with pytest.raises(InputError, match="priority"):
        schedule_routes(routes, units, depots, LAYOUT, 1.0, safety_distance_m=2.0, priority=[0, 0])


def test_shoulder_points_conflict_across_a_row() -> None:
    # Tree t5 south side from aisle 0, tree t6 north side from aisle 1: bases 3.6 m apart,
    # but the shoulders reach into the row and come within 1.1 m of each other.
    south = WorkUnit("t5:s", "t5", 0, 5.0, 60.0, shoulder_xy=((5.0, -0.5), (5.3, -0.4)))
    north = WorkUnit("t6:n", "t6", 1, 6.0, 60.0, shoulder_xy=((6.0, 0.5),))
    depots = [AislePoint(0, LAYOUT.west_x_m), AislePoint(1, LAYOUT.west_x_m)]
    naive = [_without_waits(r, (r,), [south, north], depots[r]) for r in range(2)]
    assert find_conflicts(naive, 2.0) == []  # no shoulder points recorded: bases only
    timed = schedule_routes(
        [(0,), (1,)], [south, north], depots, LAYOUT, 1.0, safety_distance_m=2.0
    )
    (conflict,) = find_conflicts(
        [
            Timeline(
                tl.robot,
                tl.depot,
                tuple(
                    Step(
                        s.unit,
                        s.unit_id,
                        s.tree,
                        s.xy,
                        8.0,
                        9.0,
                        9.0,
                        69.0,
                        s.drive_m,
                        s.shoulder_xy,
                    )
                    for s in tl.steps
                ),
            )
            for tl in timed
        ],
        2.0,
    )
    assert conflict.distance_m == pytest.approx(np.hypot(0.7, 0.9)) and not conflict.same_tree
    assert find_conflicts(timed, 2.0) == []
    assert timed[0].steps[0].shoulder_xy == south.shoulder_xy
    assert max(t.wait_s for t in timed) > 0  # one of them waited for the other


def test_split_respects_shoulder_points() -> None:
    layout, units = orchard_units(4, 12, seed=2)
    with_points = [
        WorkUnit(
            u.id,
            u.tree,
            u.aisle,
            u.x_m,
            u.service_s,
            shoulder_xy=(
                (
                    u.x_m,
                    float(layout.aisle_y(u.aisle))
                    + (1.3 if u.id.split(":")[1] == "south" else -1.3),
                ),
            ),
        )
        for u in units
    ]
    depots = headland_depots(layout, 4)
    plan = split_work(with_points, depots, layout, 1.0, safety_distance_m=2.0)
    assert find_conflicts(plan.timelines, 2.0) == []
    assert sorted(u for r in plan.routes for u in r) == list(range(len(units)))
