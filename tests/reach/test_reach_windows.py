"""A long tree (a whole row given as one tree) is covered window by window, and its
bound still holds over every candidate."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix

from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.tree_stage import Wood, plan_tree
from orchard.reach.sides import Layout, tree_sides
from orchard.reach.windows import WINDOW_M, joined_bound, joined_weights, split
from orchard.world.tree import Tree
from orchard.zones.setcover import lp_bound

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


def test_joined_bound_scales_only_the_apples_of_candidates_reaching_two_windows() -> None:
    """Hand-solved: window A holds apples a1, a2 and window B apples b1, b2; candidate
    c3 reaches a2 and b1, the others one apple each. Each window's LP alone gives every
    apple weight 1 (value 2, so every other window gives 2); joined, c3 carries weight
    2, so a2 and b1 keep 1/2 each: 3, which is the whole tree's LP (c1, c3, c4)."""
    a = np.array([[1, 0], [0, 1], [0, 1]], dtype=bool)  # c1, c2, c3 over a1, a2
    b = np.array([[1, 0], [0, 1], [1, 0]], dtype=bool)  # c3, c4, c5 over b1, b2
    parts = [(np.array([0, 1, 2]), a, np.ones(2)), (np.array([2, 3, 4]), b, np.ones(2))]
    assert joined_bound(parts, 5) == pytest.approx(3.0)


def test_joined_bound_is_a_feasible_dual_of_the_whole_lp() -> None:
    """Random rows of windows (a candidate reaches at most two neighbouring windows):
    the joined weights are a feasible dual of the LP over every candidate and every
    apple, so their sum never exceeds that LP."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        n_win, per = 4, 6
        apples = n_win * per
        sets = []
        for w in range(n_win):  # candidates of window w, some reaching into w + 1
            for _ in range(8):
                lo = w * per
                hi = min(apples, lo + per + (per if w + 1 < n_win and rng.random() < 0.4 else 0))
                row = np.zeros(apples, dtype=bool)
                row[rng.choice(np.arange(lo, hi), size=rng.integers(1, 5), replace=False)] = True
                sets.append(row)
        full = np.array(sets)
        full[np.arange(apples) % len(full), np.arange(apples)] = True  # every apple covered
        parts = []
        for w in range(n_win):
            cols = np.arange(w * per, (w + 1) * per)
            reach = np.flatnonzero(full[:, cols].any(axis=1))
            cov = full[np.ix_(reach, cols)]
            y = lp_bound(csr_matrix(cov.astype(np.float64))).y
            parts.append((reach, cov, y))
        whole = lp_bound(csr_matrix(full.astype(np.float64))).value
        every_other = max(
            sum(p[2].sum() for p in parts[0::2]), sum(p[2].sum() for p in parts[1::2])
        )
        weights = np.concatenate(joined_weights(parts, len(full)))
        assert (full.astype(np.float64) @ weights).max() <= 1.0 + 1e-9
        joined = joined_bound(parts, len(full))
        assert joined == pytest.approx(weights.sum())
        assert every_other / 2 - 1e-9 <= joined <= whole + 1e-9
