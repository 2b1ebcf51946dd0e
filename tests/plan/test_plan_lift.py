"""Shoulder moves stay in the lift's range: the planning box's height is the side's lift
range (not grown by the slack it has across the ground), and on a slope every point a
move planner accepts is in the lift range above the ground under it."""

from __future__ import annotations

import numpy as np

from orchard.collision import MovePlanner
from orchard.collision.capsules import CapsuleChecker
from orchard.plan.lift_checker import LiftChecker
from orchard.plan.tree_stage import BOX_SLACK_M, _planning_box
from orchard.reach.sides import Side, in_lift
from orchard.world.ground import FLAT, Ground

LIFT_M = (0.3, 3.5)


def _side(ground: Ground = FLAT) -> Side:
    return Side(
        "south",
        np.arange(3),
        np.array([0.0, -1.5, 1.2]),
        np.array([-1.0, -1.75, LIFT_M[0]]),
        np.array([1.0, 0.0, LIFT_M[1]]),
        row_y_m=0.0,
        ground=ground,
        lift_m=LIFT_M,
    )


def test_planning_box_grows_across_the_ground_but_not_above_the_lift() -> None:
    side = _side()
    nodes = np.array([[0.0, -1.5, 1.2], [1.2, -0.5, 3.48], [-0.3, -0.4, 0.31]])
    lo, hi = _planning_box(side, nodes)
    np.testing.assert_allclose(hi[:2], [1.2 + BOX_SLACK_M, 0.0])
    np.testing.assert_allclose(lo[:2], [-1.0, -1.75])
    assert (lo[2], hi[2]) == LIFT_M  # a zone at 3.48 m: the box still stops at 3.5 m
    # a node outside the lift (not placed by the zoning) still lies inside the box
    lo, hi = _planning_box(side, np.vstack([nodes, [0.0, -1.0, 3.6]]))
    assert hi[2] == 3.6


def test_a_detour_near_the_lift_top_goes_under_a_bar_it_could_climb_over() -> None:
    # a bar across the straight move at 3.48 m: over it the shoulder would ride 3.51 m
    # high, above the lift; under it 3.45 m
    bar = CapsuleChecker(
        np.array([[0.0, -1.75, 3.48]]), np.array([[0.0, 0.0, 3.48]]), np.array([0.01]), 0.02
    )
    side = _side()
    a, b = np.array([-0.5, -1.0, 3.49]), np.array([0.5, -1.0, 3.49])
    lo, hi = _planning_box(side, np.vstack([side.access_xyz, a, b]))
    for seed in range(4):
        move = MovePlanner(bar, lo, hi, seed=seed).move(a, b)
        assert move.status == "detour"
        assert move.path[:, 2].max() <= LIFT_M[1]
        pairs = zip(move.path[:-1], move.path[1:], strict=True)
        assert all(bar.segment_free(p, q) for p, q in pairs)


def test_on_a_slope_the_checker_refuses_what_the_lift_does_not_reach() -> None:
    # ground rising 0.3 m per metre along x: the side's box spans 0.3 + (-0.3) to 3.5 + 0.3
    gx, gy = np.meshgrid(np.arange(-3.0, 3.1, 1.0), np.arange(-3.0, 3.1, 1.0))
    ground = Ground(np.column_stack([gx.ravel(), gy.ravel(), 0.3 * gx.ravel()]), "file")
    side = _side(ground)
    free = CapsuleChecker(
        np.array([[0.0, 5.0, 0.0]]), np.array([[0.0, 5.0, 1.0]]), np.array([0.01]), 0.1
    )
    lifted = LiftChecker(free, side)
    high_low_end = np.array([-1.0, -1.0, 3.6])  # 3.9 m above the ground under it
    high_high_end = np.array([1.0, -1.0, 3.6])  # 3.3 m above it
    low_low_end = np.array([-1.0, -1.0, 0.1])  # 0.4 m above it
    low_high_end = np.array([1.0, -1.0, 0.1])  # 0.2 m below the lift's bottom
    assert free.point_free(high_low_end) and free.point_free(low_high_end)
    assert not lifted.point_free(high_low_end)
    assert lifted.point_free(high_high_end)
    assert lifted.point_free(low_low_end)
    assert not lifted.point_free(low_high_end)
    assert lifted.segment_free(high_high_end, low_low_end)
    assert not lifted.segment_free(high_high_end, high_low_end)
    assert not lifted.segment_free(low_high_end, low_low_end)


def test_the_lift_checkers_shortcut_agrees_with_the_ground_lookup() -> None:
    gx, gy = np.meshgrid(np.arange(-3.0, 3.1, 0.5), np.arange(-3.0, 3.1, 0.5))
    bumps = 0.3 * gx + 0.2 * np.sin(2.0 * gy)
    ground = Ground(np.column_stack([gx.ravel(), gy.ravel(), bumps.ravel()]), "file")
    side = _side(ground)
    free = CapsuleChecker(
        np.array([[0.0, 5.0, 0.0]]), np.array([[0.0, 5.0, 1.0]]), np.array([0.01]), 0.1
    )
    lifted = LiftChecker(free, side)
    rng = np.random.default_rng(4)
    # across the box and beyond its cells, and close to the lift's ends over the ground
    pts = rng.uniform([-2.5, -2.5, -0.5], [2.5, 0.8, 4.5], size=(600, 3))
    near = rng.uniform([-1.0, -1.75, 0.0], [1.0, 0.0, 0.0], size=(400, 3))
    ends = np.where(np.arange(400) % 2 == 0, LIFT_M[0], LIFT_M[1])
    near[:, 2] = ground.heights_m(near) + ends + rng.uniform(-0.02, 0.02, 400)
    pts = np.vstack([pts, near])
    expected = in_lift(side, pts)
    got = np.array([lifted.point_free(p) for p in pts])
    np.testing.assert_array_equal(got, expected)
    assert 300 < expected.sum() < 700  # both answers are common


def test_the_lift_checkers_float_questions_answer_as_its_array_ones() -> None:
    from orchard.collision.fast import KernelChecker

    gx, gy = np.meshgrid(np.arange(-3.0, 3.1, 1.0), np.arange(-3.0, 3.1, 1.0))
    ground = Ground(np.column_stack([gx.ravel(), gy.ravel(), 0.3 * gx.ravel()]), "file")
    side = _side(ground)
    wood = (np.array([[0.0, -1.0, 0.0]]), np.array([[0.0, -1.0, 3.0]]), np.array([0.1]))
    rng = np.random.default_rng(6)
    a = rng.uniform([-1.5, -2.0, -0.2], [1.5, 0.3, 4.2], size=(300, 3))
    b = rng.uniform([-1.5, -2.0, -0.2], [1.5, 0.3, 4.2], size=(300, 3))
    for inner in (KernelChecker(*wood, sphere_radius_m=0.05), CapsuleChecker(*wood, 0.05)):
        lifted = LiftChecker(inner, side)
        points = [lifted.point_free_xyz(*p) for p in a.tolist()]
        assert points == [lifted.point_free(p) for p in a]
        sweeps = [
            lifted.segment_free_xyz(*p, *q) for p, q in zip(a.tolist(), b.tolist(), strict=True)
        ]
        assert sweeps == [lifted.segment_free(p, q) for p, q in zip(a, b, strict=True)]
        assert 0 < sum(points) < len(points) and 0 < sum(sweeps) < len(sweeps)
