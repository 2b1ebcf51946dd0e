"""A long tree (a whole row given as one tree) is covered window by window, and its
bound still holds over every candidate."""

from __future__ import annotations

import numpy as np

from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.tree_stage import Wood, plan_tree
from orchard.reach.sides import Layout, tree_sides
from orchard.reach.windows import WINDOW_M, split
from orchard.world.tree import Tree

ROBOT = load_robot("ur5-lift")


def _row_tree(length_m: float, n: int, seed: int = 3) -> Tree:
    """Apples along a hedge ``length_m`` long, posts every 2 m."""
    rng = np.random.default_rng(seed)
    apples = np.column_stack(
        [rng.uniform(0, length_m, n), rng.normal(0, 0.2, n), rng.uniform(0.8, 2.8, n)]
    )
    xs = np.arange(0.0, length_m + 1e-9, 2.0)
    p0 = np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)])
    p1 = np.column_stack([xs, np.zeros_like(xs), np.full_like(xs, 3.0)])
    return Tree("t0", np.zeros(3), apples, np.full(n, 0.0375), p0, p1, np.full(len(xs), 0.05))


def test_only_a_long_tree_is_split_into_windows_wider_than_beta() -> None:
    short = _row_tree(8.0, 60)
    sides = tree_sides(short, Layout(), ROBOT, PlanParams().move_margin_m)
    assert split(short.apple_xyz, sides, ROBOT.beta_m) is None
    long = _row_tree(30.0, 200)
    sides = tree_sides(long, Layout(), ROBOT, PlanParams().move_margin_m)
    windows = split(long.apple_xyz, sides, ROBOT.beta_m)
    extent = np.ptp(long.apple_xyz[:, 0])
    n = int(extent // WINDOW_M)  # windows of equal width, at least WINDOW_M
    assert windows is not None and len(windows) == n == 4
    got = np.sort(np.concatenate([w.apples for w in windows]))
    assert np.array_equal(got, np.arange(long.n_apples))  # each apple in one window
    for w in windows:
        x = long.apple_xyz[w.apples, 0]
        assert x.max() - x.min() <= extent / n + 1e-9 and extent / n >= WINDOW_M
        for side in w.sides:  # shoulders stay within the window's reach
            assert side.lo[0] >= x.min() - ROBOT.beta_m / 2 - 0.05 - 1e-9
            assert side.hi[0] <= x.max() + ROBOT.beta_m / 2 + 0.05 + 1e-9


def test_a_long_tree_is_zoned_window_by_window_within_its_bound() -> None:
    tree = _row_tree(30.0, 240)
    tp = plan_tree(tree, Wood.of([tree]), Layout(), ROBOT, PlanParams(), ROBOT.beta_m)
    sides = tree_sides(tree, Layout(), ROBOT, PlanParams().move_margin_m)
    windows = split(tree.apple_xyz, sides, ROBOT.beta_m)
    assert windows is not None
    window_of = np.empty(tree.n_apples, dtype=np.int64)
    for k, w in enumerate(windows):
        window_of[w.apples] = k
    for z in tp.zones:  # zoned window by window: no zone picks apples of two windows
        assert len(set(window_of[list(z.picks)])) == 1, z.id
    picked = sorted(a for z in tp.zones for a in z.picks)
    assert picked == list(range(tree.n_apples))  # every apple picked once
    assert not tp.unreachable
    for z in tp.zones:  # every pick within reach of its zone's shoulder
        d = np.linalg.norm(tree.apple_xyz[list(z.picks)] - z.center, axis=1)
        assert d.max() <= ROBOT.beta_m / 2 + 1e-9
    # every other window's LP over all candidates that reach it: a bound on the zones
    assert 0 < tp.zones_candidate_lp_bound <= len(tp.zones)
    assert tp.zones_lower_bound <= len(tp.zones)
