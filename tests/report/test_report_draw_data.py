"""Helpers of the pictures: segment clipping, a tree's wood, plan indexing, labels, colours."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from orchard.errors import InputError
from orchard.report.clip import clip_segments
from orchard.report.draw_data import default_tree, index_plan
from orchard.report.style import format_s, robot_colours, time_unit
from orchard.report.topview import _labelled_trees
from orchard.report.treeview import MAX_WOOD_FACES, tree_wood

LO, HI = np.zeros(3), np.ones(3)


def test_clip_hand_cases():
    segs = np.array(
        [
            [[0.2, 0.2, 0.2], [0.8, 0.8, 0.8]],  # inside: unchanged
            [[-1.0, 0.5, 0.5], [2.0, 0.5, 0.5]],  # crosses: cut at x = 0 and 1
            [[2.0, 2.0, 2.0], [3.0, 3.0, 3.0]],  # outside: dropped
            [[0.5, 2.0, 0.5], [0.5, 2.0, 0.9]],  # parallel to the box, outside: dropped
            [[0.5, 0.5, 0.5], [0.5, 0.5, 1.5]],  # leaves through the top
        ]
    )
    out = clip_segments(segs, LO, HI)
    assert out.shape == (3, 2, 3)
    assert np.allclose(out[0], segs[0])
    assert np.allclose(out[1], [[0, 0.5, 0.5], [1, 0.5, 0.5]])
    assert np.allclose(out[2], [[0.5, 0.5, 0.5], [0.5, 0.5, 1.0]])
    assert clip_segments(np.zeros((0, 2, 3)), LO, HI).shape == (0, 2, 3)


def test_tree_wood_partitions_the_mesh(demo):
    plan, mesh = demo
    index = index_plan(plan)
    assert len(mesh.faces) / len(index.tree_ids) < MAX_WOOD_FACES
    parts = [tree_wood(index, mesh, t) for t in range(len(index.tree_ids))]
    assert sum(len(p) for p in parts) == len(mesh.faces)
    kd = cKDTree(index.tree_base[:, :2])
    for t, tri in enumerate(parts):
        assert len(tri) > 0
        assert (kd.query(tri.mean(axis=1)[:, :2])[1] == t).all()


def test_index_links_apples_zones_and_robots(demo):
    plan, _ = demo
    index = index_plan(plan)
    assert len(index.apple_ids) == len(plan["apples"])
    assert (index.apple_zone >= 0).sum() == sum(len(z["apples"]) for z in plan["zones"])
    assert (index.zone_robot >= 0).all()
    assert index.tree_ids[int(index.zone_tree[0])] == plan["zones"][0]["tree"]
    assert default_tree(index) in index.tree_ids
    with pytest.raises(InputError, match="'t77'"):
        index.tree_index("t77")


def test_plan_without_tree_list_uses_the_apples(demo):
    plan, _ = demo
    old = {**plan, "world": {"name": "old"}}
    index = index_plan(old)
    assert index.tree_ids == tuple(t["id"] for t in plan["world"]["tree_list"])


def test_big_blocks_label_row_ends_only(grid):
    plan, _ = grid
    index = index_plan(plan)
    labels = [index.tree_ids[i] for i in _labelled_trees(index)]
    assert labels == ["t0", "t9", "t10", "t19", "t20", "t29", "t30", "t39"]


def test_robot_colours_are_distinct():
    for n in (1, 16, 18, 33):
        colours = {tuple(round(c, 3) for c in rgba) for rgba in robot_colours(n)}
        assert len(colours) == n


def test_time_formats():
    assert format_s(75.25) == "1:15.2"
    assert format_s(3 * 3600 + 62) == "3:01:02"
    assert time_unit(100) == ("s", 1.0)
    assert time_unit(3600) == ("min", 60.0)
    assert time_unit(5 * 3600) == ("h", 3600.0)
