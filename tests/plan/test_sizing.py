"""Fleet sizing: parsing, the choice of fleet, and ``orchard size`` on demo."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from orchard.errors import InputError
from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.sizing import (
    SizeRow,
    choose_fleet,
    parse_duration_s,
    parse_fleets,
    size_fleet,
)
from orchard.validate import check_plan_folder
from orchard.world import load_world


def test_parse_fleets_and_durations() -> None:
    assert parse_fleets("1-4") == (1, 2, 3, 4)
    assert parse_fleets("8,2,4-5") == (2, 4, 5, 8)
    assert parse_duration_s("8h") == 28800.0
    assert parse_duration_s("90m") == 5400.0
    assert parse_duration_s("2d") == 172800.0
    assert parse_duration_s("3600") == 3600.0
    for bad in ("0-3", "4-2", "x", ""):
        with pytest.raises(InputError, match="--fleet"):
            parse_fleets(bad)
    for bad in ("8 hours", "-1h", "0", "inf"):
        with pytest.raises(InputError, match="--deadline"):
            parse_duration_s(bad)


def test_choose_fleet_smallest_meeting_the_deadline() -> None:
    rows = [SizeRow(1, 100.0, 90.0, 90.0), SizeRow(2, 60.0, 50.0, 45.0), SizeRow(3, 61.0, 40, 30)]
    assert choose_fleet(rows, 80.0) == (2, True)
    assert choose_fleet(rows, 100.0) == (1, True)
    assert choose_fleet(rows, 10.0) == (2, False)  # none meets it: the fastest
    assert choose_fleet(rows, None) == (2, False)


def test_orchard_size_on_demo_picks_the_smallest_fleet_meeting_the_deadline(
    cli: Any, tmp_path: Path
) -> None:
    world, robot = load_world("demo"), load_robot("ur5-lift")
    sweep = size_fleet(world, robot, PlanParams(), (1, 2))
    one, two = sweep.rows
    assert two.makespan_s < one.makespan_s
    assert all(r.old_bound_s <= r.bound_s <= r.makespan_s + 1e-9 for r in sweep.rows)
    deadline = 0.5 * (one.makespan_s + two.makespan_s)  # between the two makespans
    out = tmp_path / "size"
    run = cli(
        "size", "demo", "--fleet", "1-2", "--deadline", f"{deadline:.3f}s",
        "--out", str(out), "--workers", "1", "--quiet",
    )  # fmt: skip
    assert run.code == 0, run.err
    text = (out / "fleet_size.md").read_text(encoding="utf-8")
    assert "| 2 (chosen) |" in text and "smallest fleet that meets it is **2**" in text
    assert (out / "fleet_size.png").stat().st_size > 0
    plan = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert len(plan["robots"]) == 2
    assert plan["metrics"]["makespan_s"] == pytest.approx(two.makespan_s, abs=1e-6)
    assert check_plan_folder(out).findings == []


def test_orchard_size_bad_input_one_line(cli: Any, tmp_path: Path) -> None:
    run = cli("size", "demo", "--fleet", "3-1", "--out", str(tmp_path / "o"), "--quiet")
    assert run.code == 2 and run.err.count("\n") == 1 and "--fleet" in run.err
    assert not (tmp_path / "o").exists()


def test_the_default_sizes_stop_at_what_the_aisles_hold() -> None:
    from orchard.fleet.layout import AisleLayout, fleet_capacity
    from orchard.plan.sizing import default_fleets
    from orchard.world import load_world

    robot = load_robot("ur5-lift")
    demo = load_world("demo")  # 2 rows of 3 trees: its aisles hold 6 robots
    room = fleet_capacity(AisleLayout.from_world(demo), robot.safety_distance_m)
    assert room == 6 and default_fleets(demo, robot) == list(range(1, 7))
    assert default_fleets(load_world("tall-spindle-block"), robot) == list(range(1, 17))
    assert default_fleets(load_world("paper-tree"), robot) == list(range(1, 17))
