"""The PNG pictures: written, not blank, showing what they should, byte-for-byte repeatable."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from picture_checks import assert_picture

from orchard.errors import InputError
from orchard.report.draw_data import default_tree, index_plan
from orchard.report.gantt import draw_gantt
from orchard.report.pictures import draw_tree_from_folder, write_pictures
from orchard.report.style import MOVE_RGBA, robot_colours
from orchard.report.topview import draw_top_view
from orchard.report.treeview import draw_tree_view


def _has_colour(rgb: np.ndarray, rgba: tuple[float, ...], tol: float = 0.06) -> bool:
    return bool((np.abs(rgb - np.asarray(rgba[:3])).max(axis=2) < tol).any())


def test_top_view_shows_every_robot(demo, grid, tmp_path):
    for name, (plan, _) in (("demo", demo), ("grid", grid)):
        rgb = assert_picture(draw_top_view(plan, tmp_path / f"{name}.png"))
        for colour in robot_colours(len(plan["robots"])):
            assert _has_colour(rgb, colour), f"{name}: robot colour {colour} not drawn"


def test_tree_view_marks_detours(demo, tmp_path):
    plan, mesh = demo
    tree = "t1"
    statuses = {
        s["move"]["status"]
        for r in plan["robots"]
        for s in r["route"]
        if s["zone"].startswith(tree + "-")
    }
    assert "detour" in statuses  # the synthetic plan has detours in every tree
    rgb = assert_picture(draw_tree_view(plan, mesh, tree, tmp_path / "tree.png"))
    assert _has_colour(rgb, MOVE_RGBA["detour"])


def test_tree_view_of_a_tree_without_zones(demo, tmp_path):
    plan, mesh = demo
    bare = {**plan, "zones": [z for z in plan["zones"] if z["tree"] != "t0"]}
    bare["robots"] = [
        {**r, "route": [s for s in r["route"] if not s["zone"].startswith("t0-")]}
        for r in plan["robots"]
    ]
    assert_picture(draw_tree_view(bare, mesh, "t0", tmp_path / "bare.png"))


def test_gantt_shows_every_robot(grid, tmp_path):
    plan, _ = grid
    rgb = assert_picture(draw_gantt(plan, tmp_path / "gantt.png"))
    for colour in robot_colours(len(plan["robots"])):
        assert _has_colour(rgb, colour)


def test_same_plan_gives_identical_bytes(demo, tmp_path):
    plan, mesh = demo
    for k in range(2):
        draw_top_view(plan, tmp_path / f"top{k}.png")
        draw_tree_view(plan, mesh, "t2", tmp_path / f"tree{k}.png")
        draw_gantt(plan, tmp_path / f"gantt{k}.png")
    for name in ("top", "tree", "gantt"):
        assert (tmp_path / f"{name}0.png").read_bytes() == (tmp_path / f"{name}1.png").read_bytes()


def test_write_pictures_names_and_default_tree(demo, tmp_path):
    plan, mesh = demo
    index = index_plan(plan)
    counts = {t: sum(z["tree"] == t for z in plan["zones"]) for t in index.tree_ids}
    tree = default_tree(index)
    assert counts[tree] == max(counts.values())
    paths = write_pictures(plan, mesh, tmp_path / "out")
    assert [p.name for p in paths] == ["top_view.png", f"tree_{tree}.png", "gantt.png", "scene.glb"]
    assert all(p.stat().st_size > 1000 for p in paths)
    chosen = write_pictures(plan, mesh, tmp_path / "out2", tree_id="t4")
    assert chosen[1].name == "tree_t4.png"


def test_show_draws_from_a_plan_folder(demo_dir, tmp_path):
    out = draw_tree_from_folder(demo_dir, "t3", None)
    assert out == demo_dir / "tree_t3.png"
    assert_picture(out)
    named = draw_tree_from_folder(demo_dir, "t0", str(tmp_path / "pic.png"))
    assert named == tmp_path / "pic.png" and named.is_file()


def test_show_unknown_tree_names_it_and_valid_ids(demo_dir):
    with pytest.raises(InputError, match=r"'t99'.*t0, t1, t2"):
        draw_tree_from_folder(demo_dir, "t99", None)


def test_show_missing_files_name_the_path(demo_dir, tmp_path):
    with pytest.raises(InputError, match="plan.json"):
        draw_tree_from_folder(tmp_path, "t0", None)
    partial = tmp_path / "partial"
    partial.mkdir()
    shutil.copy(demo_dir / "plan.json", partial / "plan.json")
    with pytest.raises(InputError, match=r"partial/obstacles\.ply"):
        draw_tree_from_folder(partial, "t0", None)
    (partial / "plan.json").write_text("{not json")
    with pytest.raises(InputError, match="cannot read plan"):
        draw_tree_from_folder(partial, "t0", None)


def test_plan_without_a_field_is_an_input_error(demo, tmp_path):
    plan, _ = demo
    broken = json.loads(json.dumps(plan))
    del broken["robots"][0]["route"][0]["move"]
    with pytest.raises(InputError, match="'move'"):
        draw_gantt(broken, tmp_path / "g.png")
