"""write_plan: plan.json in one pass (the plan's text), pictures without the obstacle mesh."""

from __future__ import annotations

import json
import sys

import pytest

import orchard.report.pictures as pictures
from orchard.digest import file_sha256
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
