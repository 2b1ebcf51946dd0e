"""One reader of plan.json (orchard.plan_reader) for the validator and the pictures."""

from __future__ import annotations

import copy
import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from validate_world import GoodPlan

from orchard.errors import InputError
from orchard.plan_reader import read_plan, require_structure, structure_problems
from orchard.report.draw_data import index_plan


def folder_with(good: GoodPlan, tmp_path: Path, text: str | None) -> Path:
    folder = tmp_path / "plan"
    folder.mkdir()
    shutil.copy(good.folder / "obstacles.ply", folder / "obstacles.ply")
    if text is not None:
        (folder / "plan.json").write_text(text, encoding="utf-8")
    return folder


@pytest.mark.parametrize(
    "text", [None, "{not json", "[1, 2]", '"a string"'], ids=["none", "garbled", "list", "str"]
)
def test_validate_and_show_give_the_same_one_line(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path, text: str | None
) -> None:
    folder = folder_with(good, tmp_path, text)
    validate = cli("validate", str(folder))
    show = cli("show", str(folder), "--tree", "t0")
    assert validate.code == show.code == 2
    assert len(validate.err_lines) == 1 and "Traceback" not in validate.err
    assert validate.err == show.err
    assert "plan.json" in validate.err


def test_missing_move_path_same_message_for_validator_and_pictures(good: GoodPlan) -> None:
    plan = copy.deepcopy(good.data)
    del plan["robots"][0]["route"][1]["move"]["path"]
    problems = structure_problems(plan)
    assert [(p.kind, p.where) for p in problems] == [("format", "robots[0].route[1].move")]
    assert "'path'" in problems[0].message
    with pytest.raises(InputError, match=r"robots\[0\]\.route\[1\]\.move: has no 'path'"):
        index_plan(plan)


def test_good_plan_has_no_structural_problem(good: GoodPlan) -> None:
    assert structure_problems(good.data) == []
    require_structure(good.data, full=True)


def test_pictures_need_less_than_the_validator(good: GoodPlan) -> None:
    plan = copy.deepcopy(good.data)
    del plan["robots"][0]["reach_m"]
    assert [p.where for p in structure_problems(plan)] == ["robots[0]"]
    assert structure_problems(plan, full=False) == []


def test_nan_and_bools_are_problems(good: GoodPlan) -> None:
    plan = copy.deepcopy(good.data)
    plan["zones"][0]["center"][1] = float("nan")
    plan["robots"][1]["route"][0]["start_s"] = True
    found = {(p.kind, p.where) for p in structure_problems(plan)}
    assert found == {("number", "zones[0].center[1]"), ("format", "robots[1].route[0].start_s")}


def test_many_problems_are_capped_with_a_count(good: GoodPlan) -> None:
    plan = copy.deepcopy(good.data)
    for apple in plan["apples"]:
        apple["xyz"] = [float("inf")] * 3
    found = structure_problems(plan)
    assert len(found) == 51
    assert found[-1].message == f"and {3 * len(plan['apples']) - 50} more problems"


def test_read_plan_reads_what_the_planner_wrote(good: GoodPlan) -> None:
    assert read_plan(good.folder) == json.loads((good.folder / "plan.json").read_text())


def test_huge_numbers_are_problems_not_overflows(good: GoodPlan) -> None:
    """1e300 in a centre used to overflow the geometry (and make FCL's solvers spin)."""
    plan = copy.deepcopy(good.data)
    plan["zones"][0]["center"][0] = 1e300
    plan["robots"][0]["route"][0]["start_s"] = -1e308
    found = [(p.kind, p.where) for p in structure_problems(plan)]
    assert found == [("number", "zones[0].center[0]"), ("number", "robots[0].route[0].start_s")]


def test_validator_needs_the_obstacles_field(good: GoodPlan) -> None:
    plan = copy.deepcopy(good.data)
    del plan["obstacles"]
    assert [(p.where, p.message) for p in structure_problems(plan)] == [
        ("plan", "has no 'obstacles'")
    ]
    assert structure_problems(plan, full=False) == []
