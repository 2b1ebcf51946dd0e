"""A tree with no zones (wood encloses every apple) is drawn, not an IndexError."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import trimesh


def test_wood_enclosing_every_apple_gives_a_plan_with_pictures(
    cli: Callable[..., Any], tmp_path: Path
) -> None:
    box = trimesh.creation.box(extents=[3.0, 3.0, 3.0])
    box.apply_translation([0.0, 0.0, 1.5])
    box.export(tmp_path / "box.ply")
    (tmp_path / "apples.csv").write_text("x,y,z\n0,0,1.5\n0.2,0.1,1.4\n")
    out = tmp_path / "out"
    argv = ["plan", "--apples", str(tmp_path / "apples.csv"), "--wood", str(tmp_path / "box.ply")]
    run = cli(*argv, "--out", str(out), "--workers", "1", "--quiet")
    assert run.code == 0, run.err
    plan = json.loads((out / "plan.json").read_text())
    assert plan["zones"] == [] and len(plan["unreachable"]) == 2
    assert (out / "tree_t0.png").is_file() and (out / "scene.glb").is_file()
