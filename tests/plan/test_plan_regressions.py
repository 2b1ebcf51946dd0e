"""Regression tests: bugs found by tests, fixed in orchard/."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from plan_worlds import trunk_tree

from orchard.cli import main
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_to_dict
from orchard.validate import validate_plan_data
from orchard.world import obstacles_mesh, single_tree_world, tile_orchard


def test_zone_centre_outside_the_planning_box_does_not_crash(ur5: Robot) -> None:
    """A zone centre slid out of the canopy beyond the side's planning box; the first
    blocked move to it raises InputError('goal ... lies outside the planning box')."""
    world = single_tree_world("ring", trunk_tree(sphere_m=0.55))
    plan = plan_to_dict(plan_world(world, ur5, PlanParams()))
    assert validate_plan_data(plan, obstacles_mesh(world)) == []


PLY_BAD_INDEX = b"""ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
3 0 1 7
"""


def test_wood_mesh_with_bad_face_index_names_the_file(tmp_path: Path, capsys: Any) -> None:
    (tmp_path / "apples.csv").write_text("x,y,z\n0,0,1.5\n0.2,0,1.6\n")
    (tmp_path / "wood.ply").write_bytes(PLY_BAD_INDEX)
    code = main(
        [
            "plan",
            "--apples",
            str(tmp_path / "apples.csv"),
            "--wood",
            str(tmp_path / "wood.ply"),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "1",
            "--quiet",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1
    assert "wood.ply" in err, err


def test_a_super_spindle_block_loses_no_apple_to_a_narrow_passage(ur5: Robot) -> None:
    """Tall spindles 0.5 m apart (a super-spindle planting): a detour through the
    canopies needed more than the first OMPL budget, and its zone's 20 apples were
    left unreachable; the search is now tried again with a larger budget."""
    world = tile_orchard(
        "super-spindle", rows=2, trees_per_row=3, row_spacing_m=3.5, tree_spacing_m=0.5,
        form="tall-spindle", seed=0, headland_m=5.0,
    )  # fmt: skip
    plan = plan_world(world, ur5, PlanParams())
    assert plan.metrics.unreachable == 0
    assert validate_plan_data(plan_to_dict(plan), obstacles_mesh(world)) == []
