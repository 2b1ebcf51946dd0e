"""The row frame: rows not along x are planned turned about z, the trees kept where
they were given."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.world.frame import RowFrame, frame_along, in_world, row_frame_world
from orchard.world.tree import Tree, World


def test_a_quarter_turn_by_hand() -> None:
    """Rows along the world's y (heading 90): the frame's x is the world's y."""
    frame = RowFrame(90.0, np.array([10.0, 20.0]))
    q = frame.to_frame(np.array([[10.0, 23.0, 1.5], [9.0, 20.0, 0.0]]))
    assert q == pytest.approx(np.array([[3.0, 0.0, 1.5], [0.0, 1.0, 0.0]]), abs=1e-12)
    assert frame.to_world(q) == pytest.approx(np.array([[10.0, 23.0, 1.5], [9.0, 20.0, 0.0]]))
    assert frame.to_frame(np.array([11.0, 20.0])) == pytest.approx([0.0, -1.0], abs=1e-12)


def test_map_coordinates_go_there_and_back_to_the_same_floats() -> None:
    rng = np.random.default_rng(3)
    xyz = np.column_stack(
        [rng.uniform(500_000, 500_030, 500), rng.uniform(5_400_000, 5_400_010, 500),
         rng.uniform(0.5, 3.0, 500)]
    )  # fmt: skip
    frame = frame_along(-17.3, xyz[:, :2])
    assert np.all(frame.origin_xy == np.round(frame.origin_xy))  # whole metres, near the data
    inner = frame.to_frame(xyz)
    assert np.abs(inner[:, :2]).max() < 40.0  # small numbers to plan with
    assert np.array_equal(frame.to_world(inner), xyz)


def _stick() -> Tree:
    """Two apples by a 2 m stick standing at (3, 4)."""
    return Tree(
        id="t0",
        base_xyz=np.array([3.0, 4.0, 0.0]),
        apple_xyz=np.array([[3.0, 5.0, 1.0], [4.0, 4.0, 2.0]]),
        apple_radius_m=np.full(2, 0.04),
        branch_p0=np.array([[3.0, 4.0, 0.0]]),
        branch_p1=np.array([[3.0, 4.0, 2.0]]),
        branch_radius_m=np.array([0.05]),
    )


def test_a_world_with_a_frame_plans_its_trees_turned_and_keeps_them_as_given() -> None:
    tree = _stick()
    frame = RowFrame(90.0, np.array([3.0, 4.0]))
    world = World("w", (tree,), frame=frame)
    inner = row_frame_world(world)
    assert inner.frame is None and inner.trees[0].id == "t0"
    assert inner.trees[0].apple_xyz == pytest.approx(np.array([[1.0, 0.0, 1.0], [0.0, -1.0, 2.0]]))
    assert inner.trees[0].branch_p1 == pytest.approx(np.array([[0.0, 0.0, 2.0]]))
    back = in_world(inner, frame)
    assert back.frame is frame
    assert back.trees[0].apple_xyz == pytest.approx(tree.apple_xyz)
    assert row_frame_world(World("plain", (tree,))).trees[0] is tree  # no frame: as it is


def test_tasks_of_a_world_with_a_frame_are_in_its_rows_frame() -> None:
    from orchard.fleet import load_robot
    from orchard.params import PlanParams
    from orchard.plan.tasks import tree_tasks

    world = World("w", (_stick(),), frame=RowFrame(90.0, np.array([3.0, 4.0])))
    (task,) = tree_tasks(world, load_robot("ur5-lift"), PlanParams())
    inner = row_frame_world(world).trees[0]
    assert np.array_equal(task.tree.apple_xyz, inner.apple_xyz)
