"""A free-standing tree shaped like a row is planned as it stands, and the plan says so."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hedges import trellis

from orchard import load_robot, plan_world
from orchard.params import PlanParams
from orchard.report.summary import summary_rows
from orchard.report.warnings import plan_warnings
from orchard.world import load_world
from orchard.world.frame import RowFrame
from orchard.world.orchard import single_tree_world
from orchard.world.row_shape import row_like, shaped_like_a_row
from orchard.world.tree import Tree


def _hedge(length_m: float = 5.0, n: int = 120) -> Tree:
    """Apples along a hedge on y = 0 with posts every metre and two wires."""
    rng = np.random.default_rng(2)
    wood = trellis(length_m)
    xyz = np.column_stack(
        [rng.uniform(0.2, length_m - 0.2, n), rng.normal(0, 0.25, n), rng.uniform(0.6, 2.8, n)]
    )
    xyz[:, 1] += np.where(np.abs(xyz[:, 1]) < 0.07, np.sign(xyz[:, 1] + 1e-9) * 0.07, 0.0)
    return Tree(
        id="t0",
        base_xyz=np.array([length_m / 2, 0.0, 0.0]),
        apple_xyz=xyz,
        apple_radius_m=np.full(n, 0.035),
        wood_vertices=np.asarray(wood.vertices, dtype=np.float64),
        wood_faces=np.asarray(wood.faces, dtype=np.int64),
        form="loaded",
    )


def _turn(warning: str) -> float:
    """The rotation a warning advises, in degrees."""
    said = re.search(r"rotate the files by (-?[\d.]+) degrees about z", warning)
    assert said is not None, warning
    return float(said[1])


@pytest.fixture(scope="module")
def hedge_plan():
    return plan_world(single_tree_world("hedge", _hedge()), load_robot("ur5-lift"), PlanParams())


def test_a_hedge_standing_free_is_flagged_with_its_crossing_moves(hedge_plan) -> None:
    (warning,) = plan_warnings(hedge_plan)
    moves = [m for side in hedge_plan.trees[0].sides for m in side.moves]
    crossing = [m for m in moves if np.any(np.diff(np.sign(m.path[:, 1])) != 0)]
    assert crossing  # the free tree is worked from both faces through the trellis
    said = re.search(r"(\d+) of its (\d+) shoulder moves cross", warning)
    assert said is not None and int(said[2]) == len(moves)
    # counted across the apples' own line, a fraction of a degree off y = 0
    assert abs(int(said[1]) - len(crossing)) <= 1 and int(said[1]) > 0
    assert ("warning", warning) in summary_rows(hedge_plan)


@pytest.mark.parametrize("world", ["paper-tree", "demo"])
def test_trees_and_rows_are_not_flagged(world: str) -> None:
    plan = plan_world(load_world(world), load_robot("ur5-lift"), PlanParams())
    assert plan_warnings(plan) == []
    assert all(label != "warning" for label, _ in summary_rows(plan))


def test_a_hedge_along_y_is_told_to_turn() -> None:
    hedge = _hedge()
    turned = Tree(
        id="t0",
        base_xyz=hedge.base_xyz[[1, 0, 2]],
        apple_xyz=hedge.apple_xyz[:, [1, 0, 2]].copy(),
        apple_radius_m=hedge.apple_radius_m,
        wood_vertices=hedge.wood_vertices[:, [1, 0, 2]].copy(),
        wood_faces=hedge.wood_faces[:, [0, 2, 1]].copy(),
        form="loaded",
    )
    plan = plan_world(single_tree_world("turned", turned), load_robot("ur5-lift"), PlanParams())
    (warning,) = plan_warnings(plan)
    assert abs(_turn(warning) - 90.0) < 2.0


def test_a_hedge_at_an_angle_is_told_how_far_to_turn() -> None:
    turned = RowFrame(30.0).tree_to_world(_hedge())
    assert shaped_like_a_row(turned) and not row_like(turned)
    plan = plan_world(single_tree_world("turned", turned), load_robot("ur5-lift"), PlanParams())
    (warning,) = plan_warnings(plan)
    assert abs(_turn(warning) + 30.0) < 2.0  # the apples' line, estimated from them
