"""A digitised tree in map coordinates (kilometres from the origin) plans and validates
as it does near the origin."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from orchard.fleet.robot import Robot
from orchard.output import write_plan
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import Tree, load_world, single_tree_world
from orchard.world.export import wood_arrays

OFFSET = np.array([512_345.6, 5_412_345.6, 0.0])  # a UTM easting and northing, metres


def _mesh_tree(offset: np.ndarray, float32: bool) -> Tree:
    """The catalog's tall-spindle tree as a loaded tree (wood as a mesh, as from a file),
    moved by ``offset``; ``float32``: its vertices stored in float32, as many mesh files
    hold them (far from the origin that collapses some triangles to zero area)."""
    tree = load_world("tall-spindle-tree").trees[0]
    verts, faces = wood_arrays(tree)
    verts = verts + offset
    if float32:
        verts = verts.astype(np.float32).astype(np.float64)
    return Tree(
        "t0", tree.base_xyz + offset, tree.apple_xyz + offset, tree.apple_radius_m,
        wood_vertices=verts, wood_faces=faces,
    )  # fmt: skip


def test_far_from_the_origin_the_plan_is_the_same_and_valid(ur5: Robot, tmp_path: Path) -> None:
    near = plan_world(single_tree_world("near", _mesh_tree(np.zeros(3), False)), ur5)
    for float32 in (False, True):
        world = single_tree_world("far", _mesh_tree(OFFSET, float32))
        plan = plan_world(world, ur5)
        assert plan.metrics.unreachable == 0
        if not float32:  # the same tree, moved: as many zones, within one
            assert abs(plan.metrics.zones - near.metrics.zones) <= 1
        out = write_plan(plan, tmp_path / f"far{int(float32)}")
        assert validate_plan(out) == []
