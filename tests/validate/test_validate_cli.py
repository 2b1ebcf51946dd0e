"""``orchard validate``: exit 0 when clean, 1 with one line per finding, 2 on bad input."""

from __future__ import annotations

import copy
import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from validate_world import GoodPlan

from orchard.validate import validate_plan_data


def plan_folder(good: GoodPlan, folder: Path, plan: dict[str, Any] | None) -> Path:
    """A copy of the good plan folder, with ``plan`` as its plan.json (None: no plan.json)."""
    folder.mkdir()
    shutil.copy(good.folder / "obstacles.ply", folder / "obstacles.ply")
    if plan is not None:
        (folder / "plan.json").write_text(json.dumps(plan), encoding="utf-8")
    return folder


def test_clean_plan_exits_0(good: GoodPlan, cli: Callable[..., Any]) -> None:
    run = cli("validate", str(good.folder))
    assert run.code == 0 and run.err == ""
    assert len(run.out_lines) == 1
    valid, arm = run.out_lines[0].split("; ")
    assert valid == f"{good.folder}: plan is valid"
    assert arm.startswith("arm: 60 approaches swept, smallest clearance 0.0")


def test_broken_plan_exits_1_one_line_per_finding(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    plan = copy.deepcopy(good.data)
    plan["robots"][0]["route"][0]["picks"].pop()  # coverage
    plan["robots"][1]["route"][1]["end_s"] -= 2.0  # timing
    plan["metrics"]["makespan_s"] += 1.0  # metrics
    expected = [str(f) for f in validate_plan_data(plan, good.mesh)]
    assert len(expected) >= 3
    folder = plan_folder(good, tmp_path / "broken", plan)
    run = cli("validate", str(folder))
    assert run.code == 1
    assert run.out_lines == expected
    assert run.err_lines == [f"{len(expected)} finding(s) in {folder}"]


def test_folder_without_plan_exits_2(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    folder = plan_folder(good, tmp_path / "empty", None)
    run = cli("validate", str(folder))
    assert run.code == 2 and run.out == ""
    assert len(run.err_lines) == 1 and "Traceback" not in run.err
    assert str(folder) in run.err and "plan.json" in run.err


def test_plan_that_is_not_json_exits_2(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    folder = plan_folder(good, tmp_path / "garbled", None)
    (folder / "plan.json").write_text('{"format": "orchard-plan/1", "apples": [', encoding="utf-8")
    run = cli("validate", str(folder))
    assert run.code == 2 and run.out == ""
    assert len(run.err_lines) == 1 and "plan.json" in run.err


def test_missing_obstacle_file_exits_2(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    folder = plan_folder(good, tmp_path / "no_mesh", good.data)
    (folder / "obstacles.ply").unlink()
    run = cli("validate", str(folder))
    assert run.code == 2 and run.out == ""
    assert len(run.err_lines) == 1 and "obstacles.ply" in run.err


def test_workers_give_the_same_lines(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path, monkeypatch: Any
) -> None:
    import orchard.validate.queries as queries

    monkeypatch.setattr(queries, "TASK_QUERIES", 8)  # several tasks for the two workers
    plan = copy.deepcopy(good.data)
    plan["robots"][0]["route"][0]["picks"].pop()  # coverage
    folder = plan_folder(good, tmp_path / "broken", plan)
    serial, pooled = cli("validate", str(folder)), cli("validate", str(folder), "--workers", "2")
    assert serial.code == pooled.code == 1
    assert pooled.out_lines == serial.out_lines and pooled.err_lines == serial.err_lines
    clean = cli("validate", str(good.folder), "--workers", "2")
    assert clean.code == 0 and clean.out == cli("validate", str(good.folder)).out


def test_bad_workers_or_scheduler_exit_2(good: GoodPlan, cli: Callable[..., Any]) -> None:
    for args, message in (
        (("--workers", "0"), "--workers must be a positive integer, got 0"),
        (("--scheduler", "tcp://127.0.0.1:1"), "needs --engine dask"),
    ):
        run = cli("validate", str(good.folder), *args)
        assert run.code == 2 and run.out == "", args
        assert run.err_lines == [message] or (len(run.err_lines) == 1 and message in run.err)


def test_a_number_too_long_to_read_exits_2_in_one_line(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    folder = plan_folder(good, tmp_path / "p", None)
    text = json.dumps(good.data).replace('"metrics": {', '"metrics": {"note": ' + "9" * 5000 + ", ")
    (folder / "plan.json").write_text(text, encoding="utf-8")
    run = cli("validate", str(folder))
    assert run.code == 2 and len(run.err_lines) == 1 and "Traceback" not in run.err
    assert "a number too long to read" in run.err


def test_duplicate_zone_and_robot_ids_are_findings(good: GoodPlan) -> None:
    plan = copy.deepcopy(good.data)
    plan["zones"][1]["id"] = plan["zones"][0]["id"]
    if len(plan["robots"]) > 1:
        plan["robots"][1]["id"] = plan["robots"][0]["id"]
    lines = [str(f) for f in validate_plan_data(plan, good.mesh)]
    assert f"format: zones: duplicate zone ids: {plan['zones'][0]['id']!r}" in lines
    if len(plan["robots"]) > 1:
        assert f"format: robots: duplicate robot ids: {plan['robots'][0]['id']!r}" in lines


def test_a_nan_vertex_in_the_obstacle_file_exits_2(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    # a NaN vertex would silently drop its triangles from every check
    from orchard.obstacle_file import read_layout

    folder = plan_folder(good, tmp_path / "p", good.data)
    layout = read_layout(folder / "obstacles.ply")
    assert layout is not None
    data = bytearray((folder / "obstacles.ply").read_bytes())
    data[layout.data_offset : layout.data_offset + 8] = b"\x00\x00\x00\x00\x00\x00\xf8\x7f"
    (folder / "obstacles.ply").write_bytes(bytes(data))
    run = cli("validate", str(folder))
    assert run.code == 2 and len(run.err_lines) == 1
    assert "non-finite vertex coordinates" in run.err


def test_an_obstacle_file_emptied_or_swapped_is_a_wood_finding(
    good: GoodPlan, tmp_path: Path
) -> None:
    """Found by tamper testing: the validator checked the plan against whatever wood it
    was given (an emptied file gave 'no wood', and the plan was valid)."""
    from orchard.obstacle_file import write_pieces
    from orchard.validate import validate_plan

    ids = [t["id"] for t in good.data["world"]["tree_list"]]
    assert all(t["wood_faces"] > 0 for t in good.data["world"]["tree_list"])
    empty = plan_folder(good, tmp_path / "empty", good.data)
    write_pieces(
        empty / "obstacles.ply", ids, [(0, 0)] * len(ids),
        lambda k: (np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)),
    )  # fmt: skip
    found = [f for f in validate_plan(empty) if f.kind == "wood"]
    assert [f.where for f in found] == ids
    assert all("holds 0 triangles" in f.message for f in found)


def test_an_obstacle_file_changed_after_planning_is_a_wood_finding(
    good: GoodPlan, tmp_path: Path
) -> None:
    """Found by tamper testing: a vertex moved (the same triangles, the same pieces)
    validated against itself. A plan recording the file's sha256 (every plan orchard
    writes) now holds the file to it."""
    from orchard.digest import file_sha256
    from orchard.obstacle_file import read_layout
    from orchard.validate import validate_plan

    data = copy.deepcopy(good.data)
    data["obstacles_sha256"] = file_sha256(good.folder / "obstacles.ply")
    kept = plan_folder(good, tmp_path / "kept", data)
    assert validate_plan(kept) == []
    moved = plan_folder(good, tmp_path / "moved", data)
    layout = read_layout(moved / "obstacles.ply")
    assert layout is not None
    raw = bytearray((moved / "obstacles.ply").read_bytes())
    raw[layout.data_offset] ^= 0x01  # the first vertex's x, moved in its last bit
    (moved / "obstacles.ply").write_bytes(bytes(raw))
    found = validate_plan(moved)
    assert [(f.kind, f.where) for f in found] == [("wood", "obstacles")]
    assert "not the one the plan was made with" in found[0].message
    assert data["obstacles_sha256"][:12] in found[0].message
