"""write_plan: plan.json in one pass (the plan's text), pictures without the obstacle mesh."""

from __future__ import annotations

import json
import sys

import pytest

import orchard.report.pictures as pictures
from orchard.digest import file_sha256
from orchard.errors import InputError
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import dumps_plan, plan_to_dict
from orchard.world import load_world


@pytest.fixture(scope="module")
def demo_plan(ur5):
    return plan_world(load_world("demo"), ur5, PlanParams(fleet=2))


def test_folder_holds_the_plans_text_and_pictures_need_no_obstacle_file(
    demo_plan, tmp_path, monkeypatch
):
    def no_mesh(*_args: object) -> None:
        raise AssertionError("the pictures read the obstacle mesh")

    monkeypatch.setattr(pictures, "load_plan_obstacles", no_mesh)
    monkeypatch.setattr(pictures, "read_plan_obstacles", no_mesh)
    out = write_plan(demo_plan, tmp_path / "out")
    text = (out / "plan.json").read_text(encoding="utf-8")
    digest = file_sha256(out / "obstacles.ply")
    assert text == dumps_plan(plan_to_dict(demo_plan, obstacles_sha256=digest))
    assert json.loads(text)["obstacles_sha256"] == digest
    names = {p.name for p in out.iterdir()}
    assert {"plan.json", "obstacles.ply", "summary.md", "top_view.png", "scene.glb"} <= names
    assert any(n.startswith("tree_") and n.endswith(".png") for n in names)


def test_output_import_does_not_load_matplotlib():
    import subprocess

    code = "import sys, orchard.output, orchard.output.folder, orchard.report.progress; "
    code += "print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


def _files(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _watch_helper(monkeypatch):
    """Record the helper pools made and the jobs handed to them."""
    import orchard.engine.local as local

    seen = {"pools": [], "jobs": []}
    make, hand = local.new_pool, local.submit

    def new_pool(*args, **kwargs):
        seen["pools"].append(make(*args, **kwargs))
        return seen["pools"][-1]

    def submit(pool, fn, *args):
        seen["jobs"].append(fn.__name__)
        return hand(pool, fn, *args)

    monkeypatch.setattr(local, "new_pool", new_pool)
    monkeypatch.setattr(local, "submit", submit)
    return seen


def test_a_large_worlds_folder_written_beside_a_helper_has_the_same_bytes(
    demo_plan, tmp_path, monkeypatch
):
    import orchard.output.plan_folder as plan_folder

    seen = _watch_helper(monkeypatch)
    alone = write_plan(demo_plan, tmp_path / "alone")
    assert seen == {"pools": [], "jobs": []}  # a small world: this process alone
    monkeypatch.setattr(plan_folder, "HELPER_MIN_TREES", 1)  # demo's trees count as large
    beside = write_plan(demo_plan, tmp_path / "beside")
    assert len(seen["pools"]) == 1  # the obstacle file and the PNGs were the helper's
    assert seen["jobs"] == ["_obstacles_and_digest", "_import_drawing", "_drawings"]
    assert _files(beside) == _files(alone)
    assert json.loads((beside / "plan.json").read_text())["obstacles_sha256"] == file_sha256(
        beside / "obstacles.ply"
    )


def test_a_failure_beside_the_helper_leaves_no_folder_and_no_helper(
    demo_plan, tmp_path, monkeypatch
):
    import multiprocessing

    import orchard.output.plan_folder as plan_folder
    import orchard.report.scene as scene

    def broken(*_args: object, **_kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(plan_folder, "HELPER_MIN_TREES", 1)
    monkeypatch.setattr(scene, "write_scene_glb", broken)
    seen = _watch_helper(monkeypatch)
    before = set(multiprocessing.active_children())
    with pytest.raises(InputError, match="No space left on device"):
        write_plan(demo_plan, tmp_path / "out")
    assert len(seen["pools"]) == 1 and "_drawings" in seen["jobs"]  # it failed beside one
    assert not (tmp_path / "out").exists()
    assert list(tmp_path.iterdir()) == []  # no temporary folder either
    assert set(multiprocessing.active_children()) <= before  # the helper was ended
