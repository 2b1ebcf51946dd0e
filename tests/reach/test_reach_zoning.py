"""Reach-aware zoning on hand-built trees and on a catalog tree."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.collision import FclScene, reachable_from
from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.tasks import run_task, tree_tasks
from orchard.plan.tree_stage import Wood, plan_tree
from orchard.reach.sides import Layout
from orchard.world import load_world
from orchard.world.tree import Tree
from orchard.zones import fit_zones

ROBOT = load_robot("ur5-lift")


def _tree(apples: np.ndarray, p0: np.ndarray, p1: np.ndarray, r: np.ndarray) -> Tree:
    return Tree("t0", np.zeros(3), apples, np.full(len(apples), 0.0375), p0, p1, r)


def _wall_tree() -> Tree:
    """Two apples 0.4 m apart with a wall of overlapping vertical capsules between them,
    wider than the arm's reach and taller than the lift."""
    apples = np.array([[0.0, -0.2, 1.5], [0.0, 0.2, 1.5]])
    xs = np.arange(-2.0, 2.0001, 0.04)
    p0 = np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)])
    p1 = np.column_stack([xs, np.zeros_like(xs), np.full_like(xs, 4.5)])
    return _tree(apples, p0, p1, np.full(len(xs), 0.03))


def _plan(tree: Tree, zoning: str = "cover"):
    params = PlanParams(zoning=zoning)
    return plan_tree(tree, Wood.of([tree]), Layout(), ROBOT, params, ROBOT.beta_m)


def test_trunk_through_the_enclosing_centre_still_one_zone() -> None:
    # two apples 0.6 m apart; their enclosing ball's centre lies inside a trunk. From
    # beside the trunk both straight approaches clear it (by hand: 0.21 m from the axis
    # against 0.05 + 0.045 m), so one zone is enough.
    apples = np.array([[-0.3, 0.0, 1.5], [0.3, 0.0, 1.5]])
    tree = _tree(apples, np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 3.4]]), np.array([0.05]))
    tp = _plan(tree)
    assert len(tp.zones) == 1 and not tp.unreachable
    centre = tp.zones[0].center
    assert np.linalg.norm(centre[:2]) > 0.05 + ROBOT.swept_radius_m


def test_a_wall_of_wood_between_two_close_apples_needs_two_zones() -> None:
    # two apples 0.4 m apart (one zone without wood: obstacle-free k = 1), with a wall
    # of overlapping vertical capsules between them that is wider than the arm's reach
    # and taller than the lift: no shoulder position sees both, so by hand 2 zones.
    tree = _wall_tree()
    apples = tree.apple_xyz
    assert fit_zones(apples, ROBOT.beta_m).k == 1
    tp = _plan(tree)
    assert len(tp.zones) == 2 and not tp.unreachable
    assert tp.zones_candidate_lp_bound <= len(tp.zones) + 1e-9
    assert tp.zones_candidate_lp_bound > 1.5  # the candidates prove 2 are needed


@pytest.fixture(scope="module")
def spindle():
    world = load_world("tall-spindle-tree")
    task = tree_tasks(world, ROBOT, PlanParams())[0]
    return task, run_task(task)


def test_catalog_tree_zones_are_exact_and_bounded(spindle) -> None:
    task, tp = spindle
    tree = task.tree
    assert tp.zones_lower_bound <= len(tp.zones)
    assert tp.zones_candidate_lp_bound <= len(tp.zones) + 1e-9
    scene = FclScene(
        task.wood.p0, task.wood.p1, task.wood.radius_m, sphere_radius_m=ROBOT.swept_radius_m
    )
    picked = []
    for zone in tp.zones:
        pts = tree.apple_xyz[list(zone.picks)]
        assert np.all(np.linalg.norm(pts - zone.center, axis=1) <= ROBOT.beta_m / 2 + 1e-9)
        assert scene.point_free(zone.center)
        ok = reachable_from(
            zone.center,
            pts,
            tree.apple_radius_m[list(zone.picks)],
            scene,
            arm_radius_m=ROBOT.arm_radius_m,
            stem_allowance_m=0.05 + ROBOT.arm_radius_m,
        )
        assert ok.all()
        picked += list(zone.picks)
    lost = [a for a, _ in tp.unreachable]
    assert sorted(picked + lost) == list(range(tree.n_apples))


def test_reach_aware_needs_no_more_zones_than_hopp_repaired(spindle) -> None:
    task, tp = spindle
    hopp = plan_tree(
        task.tree, task.wood, task.layout, ROBOT, PlanParams(zoning="hopp"), ROBOT.beta_m
    )
    assert len(tp.zones) <= len(hopp.zones)
    assert len(tp.unreachable) <= len(hopp.unreachable)


def test_certified_reach_bound_sees_the_wall() -> None:
    # the wall tree above: the obstacle-free bound is 1, the certified reach-aware bound
    # proves that no shoulder position anywhere in the workspace picks both apples
    from orchard.reach.bounds import reach_bound
    from orchard.reach.candidates import workspace
    from orchard.reach.sides import tree_sides

    tree = _wall_tree()
    apples = tree.apple_xyz
    sides = tree_sides(tree, Layout(), ROBOT, PlanParams().move_margin_m)
    b = reach_bound(
        [workspace(s) for s in sides],
        apples,
        tree.apple_radius_m,
        (tree.branch_p0, tree.branch_p1, tree.branch_radius_m),
        reach_m=ROBOT.beta_m / 2,
        shoulder_radius_m=ROBOT.swept_radius_m,
        arm_radius_m=ROBOT.arm_radius_m,
        stop_m=0.05 + ROBOT.arm_radius_m,
    )
    assert b.value > 1.5


def test_certified_reach_bound_never_exceeds_the_zones_planned(spindle) -> None:
    from orchard.reach.bounds import reach_bound
    from orchard.reach.candidates import workspace
    from orchard.reach.sides import tree_sides

    task, tp = spindle
    picked = sorted(a for z in tp.zones for a in z.picks)
    sides = tree_sides(task.tree, task.layout, ROBOT, PlanParams().move_margin_m)
    b = reach_bound(
        [workspace(s) for s in sides],
        task.tree.apple_xyz[picked],
        task.tree.apple_radius_m[picked],
        (task.wood.p0, task.wood.p1, task.wood.radius_m),
        reach_m=ROBOT.beta_m / 2,
        shoulder_radius_m=ROBOT.swept_radius_m,
        arm_radius_m=ROBOT.arm_radius_m,
        stop_m=0.05 + ROBOT.arm_radius_m,
        min_cell_m=0.06,
    )
    assert 0 < b.value <= len(tp.zones) + 1e-9
    assert b.value <= tp.zones_candidate_lp_bound + 1e-6


def test_apples_inside_the_wood_are_unreachable_and_need_no_zones() -> None:
    apples = np.array([[0.0, 0.0, 1.4], [0.1, 0.0, 1.5], [0.0, 0.1, 1.6]])
    tree = _tree(apples, np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 3.0]]),
                 np.array([0.5]))  # fmt: skip
    tp = _plan(tree)
    assert tp.zones == ()
    assert sorted(a for a, _ in tp.unreachable) == [0, 1, 2]
    assert all("no free shoulder position" in why for _, why in tp.unreachable)
    assert tp.zones_lower_bound == 0  # nothing is picked, so no zone is needed


def _approach_clearances(tp, task, robot) -> dict[int, tuple[np.ndarray, float]]:
    """Per picked apple: its zone's centre and how far the approach, swept as ``robot``
    checks it, passes from the wood beyond the arm's radius (numpy reference)."""
    from orchard.collision import CapsuleChecker
    from orchard.collision.reach import approach_ends
    from orchard.reach.approach import arm_sweep

    _, stop_m = arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, task.params.stem_allowance_m)
    wood = CapsuleChecker(task.wood.p0, task.wood.p1, task.wood.radius_m, sphere_radius_m=0.0)
    tree = task.tree
    out = {}
    for z in tp.zones:
        for j in z.picks:
            end = approach_ends(z.center[None], tree.apple_xyz[j][None],
                                tree.apple_radius_m[j : j + 1], stop_m)[0]  # fmt: skip
            out[j] = (z.center, wood.clearance(z.center, end) - robot.arm_radius_m)
    return out


def test_an_approach_within_the_arm_clearance_is_planned_differently() -> None:
    """The same tree planned by an arm without clearance and by one with 10 mm: every
    approach the first plan makes within 10 mm of a branch is gone from the second (the
    apple is picked from another zone centre, or is unreachable with a reason), and
    every approach of the second keeps the 10 mm."""
    import dataclasses

    tight = dataclasses.replace(ROBOT, arm_clearance_m=0.0)
    careful = dataclasses.replace(ROBOT, arm_clearance_m=0.01)
    world = load_world("tall-spindle-tree")
    plans = {}
    for name, robot in (("tight", tight), ("careful", careful)):
        (task,) = tree_tasks(world, robot, PlanParams())
        tp = run_task(task)
        plans[name] = (tp, _approach_clearances(tp, task, careful))
    tight_app, (tp_c, careful_app) = plans["tight"][1], plans["careful"]
    grazing = [j for j, (_, c) in tight_app.items() if c < 0.01]
    assert len(grazing) >= 3  # the tree has approaches that graze a branch
    lost = dict(tp_c.unreachable)
    for j in grazing:
        assert j in lost or not np.allclose(careful_app[j][0], tight_app[j][0]), j
        assert j not in lost or lost[j]  # unreachable apples carry their reason
    assert min(c for _, c in careful_app.values()) >= 0.01 - 1e-6


def test_refinement_adds_lattice_neighbours_of_the_lp_support() -> None:
    """A refinement level keeps every candidate so far and adds only free points at the
    level's lattice steps around the positions the LP uses; with more candidates the LP
    bound over them can only fall."""
    from orchard.plan.tree_stage import _scene, reach_oracle
    from orchard.reach.candidates import in_workspace, workspace
    from orchard.reach.cover import _lp_support, cover_tree, tree_coverage
    from orchard.reach.sides import tree_sides

    (task,) = tree_tasks(load_world("tall-spindle-tree"), ROBOT, PlanParams())
    scene = _scene(task.wood, ROBOT.swept_radius_m)
    oracle = reach_oracle(task.wood, scene, ROBOT, task.params)
    sides = tree_sides(task.tree, task.layout, ROBOT, task.params.move_margin_m)
    xyz, r, reach = task.tree.apple_xyz, task.tree.apple_radius_m, task.beta_m / 2
    coarse = tree_coverage(oracle, sides, xyz, r, reach, spacing_m=0.3, levels_m=())
    fine = tree_coverage(oracle, sides, xyz, r, reach, spacing_m=0.3, levels_m=(0.15,))
    n0 = len(coarse.cands)
    assert len(fine.cands) > n0
    np.testing.assert_array_equal(fine.cands[:n0], coarse.cands)
    np.testing.assert_array_equal(fine.cov[:n0], coarse.cov)
    support = coarse.cands[_lp_support(coarse)]
    new = fine.cands[n0:]
    steps = (new[:, None, :] - support[None, :, :]) / 0.15
    on_lattice = np.all(np.abs(steps - np.round(steps)) < 1e-6, axis=2)
    one_step = np.all(np.abs(np.round(steps)) <= 1, axis=2)
    assert np.all(np.any(on_lattice & one_step, axis=1))  # a neighbour of a support point
    for s, side in enumerate(sides):
        mine = fine.side_of[n0:] == s
        assert np.all(in_workspace(new[mine], *workspace(side)))
    assert oracle.free_points(new).all()
    seed = 3
    lp_coarse = cover_tree(coarse, xyz, seed).candidate_lp_bound
    lp_fine = cover_tree(fine, xyz, seed).candidate_lp_bound
    assert lp_fine <= lp_coarse + 1e-6  # both certified duals of the LPs


def test_tree_sides_reach_their_own_aisles_between_uneven_rows() -> None:
    # rows at y = 0, 3 and 8: row 1's south aisle lies 1.5 m away, its north aisle 2.5 m;
    # outer aisles half the 3.5 m spacing out
    from orchard.reach.sides import Layout

    layout = Layout(row_spacing_m=3.5, tree_spacing_m=1.0, row_lines_m=(0.0, 3.0, 8.0))
    assert layout.half_aisles_m(0) == (1.75, 1.5)
    assert layout.half_aisles_m(1) == (1.5, 2.5)
    assert layout.half_aisles_m(2) == (2.5, 1.75)
    assert Layout(row_spacing_m=3.5).half_aisles_m(1) == (1.75, 1.75)


def test_an_apple_beyond_the_lift_and_the_arm_says_so() -> None:
    from orchard.reach.sides import Side
    from orchard.reach.zoning import out_of_lift

    side = Side("all", np.arange(2), np.zeros(3), np.zeros(3), np.ones(3), lift_m=(0.3, 3.5))
    assert "lift_max_m + reach_m = 4.35 m" in str(out_of_lift(np.array([0, 0, 4.5]), [side], 0.85))
    assert out_of_lift(np.array([0.0, 0.0, 4.3]), [side], 0.85) is None
    assert out_of_lift(np.array([0.0, 0.0, -0.6]), [side], 0.85) is not None  # under 0.3 - 0.85


def test_lattice_neighbours_sorted_once_each() -> None:
    """``neighbours``: the 26 lattice steps of each point, rounded, each point once, sorted
    by x, then y, then z (numpy's unique rows), with -0.0 and 0.0 one point."""
    from orchard.reach.candidates import neighbours

    rng = np.random.default_rng(2)
    lattice = np.round(rng.integers(-4, 5, size=(60, 3)) * 0.15, 9)  # overlapping neighbours
    shell = rng.normal(size=(40, 3))
    for points in (lattice, shell, np.r_[lattice, lattice[:5]], np.zeros((0, 3))):
        got = neighbours(points, 0.075)
        steps = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1)
                          for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)])  # fmt: skip
        every = np.round((points[:, None, :] + 0.075 * steps).reshape(-1, 3), 9) + 0.0
        np.testing.assert_array_equal(got, np.unique(every, axis=0).reshape(-1, 3))
    zeros = neighbours(np.array([[0.075, -1e-12, 1.0], [-0.075, 1e-12, 1.0]]), 0.075)
    assert len(zeros) == 2 * 26 - 9  # the 9 of the plane x = 0 are neighbours of both
    assert not np.any(np.signbit(zeros) & (zeros == 0.0))
