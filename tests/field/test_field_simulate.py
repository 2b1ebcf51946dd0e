"""Simulated execution of the hand-built plan: seeded, faithful to the plan, and its options."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from field_plans import Written

from orchard.errors import InputError
from orchard.field.events import events_text, read_events
from orchard.field.run import run_simulate
from orchard.field.simulate import Breakdown, FieldModel, parse_duration_s, simulate_plan


def test_a_perfect_field_picks_every_apple_on_time(two: Written) -> None:
    events = simulate_plan(two.data, FieldModel())
    picked = [e.apple for e in events]
    assert all(e.event == "picked" for e in events)
    planned = [a for r in two.data["robots"] for s in r["route"] for a in s["picks"]]
    assert sorted(picked) == sorted(planned)
    # No noise: each robot's last pick is its step's end.
    for robot in two.data["robots"]:
        last = max(e.t_s for e in events if e.robot == robot["id"])
        assert last == pytest.approx(robot["route"][-1]["end_s"], abs=1e-6)
    assert [e.t_s for e in events] == sorted(e.t_s for e in events)


def test_same_seed_same_bytes(two: Written) -> None:
    model = FieldModel(pick_failure=0.3, retries=1, found=0.3, missing=0.1, time_noise=0.2, seed=5)
    a = events_text(simulate_plan(two.data, model))
    assert a == events_text(simulate_plan(two.data, model))
    other = FieldModel(pick_failure=0.3, retries=1, found=0.3, missing=0.1, time_noise=0.2, seed=6)
    assert a != events_text(simulate_plan(two.data, other))


def test_failures_retries_and_found(two: Written, tmp_path: Path) -> None:
    always = simulate_plan(two.data, FieldModel(pick_failure=1.0, retries=2, found=1.0))
    kinds = Counter(e.event for e in always)
    assert kinds == {"failed": 3 * 8, "found": 8}  # three tries per apple, one find per apple
    found = [e for e in always if e.event == "found"]
    assert len({e.apple for e in found}) == 8
    path = tmp_path / "e.jsonl"
    path.write_text(events_text(always), encoding="utf-8")
    assert len(read_events(path, two.data)) == len(always)  # the file passes the reader


def test_a_robot_down_for_good_stops_reporting(two: Written) -> None:
    events = simulate_plan(two.data, FieldModel(down=(Breakdown("r1", 12.0),)))
    r1 = [e for e in events if e.robot == "r1"]
    assert r1[-1].event == "down" and r1[-1].t_s == 12.0
    assert all(e.t_s <= 12.0 for e in r1)
    back = simulate_plan(two.data, FieldModel(down=(Breakdown("r1", 12.0, 100.0),)))
    r1 = [e for e in back if e.robot == "r1"]
    assert [e.event for e in r1].count("up") == 1
    assert sum(e.event == "picked" for e in r1) == 4
    assert max(e.t_s for e in r1) > 112.0
    until = simulate_plan(two.data, FieldModel(until_s=20.0))
    assert until and all(e.t_s <= 20.0 for e in until)


def test_options_are_checked(two: Written, tmp_path: Path) -> None:
    assert parse_duration_s("2h", "x") == 7200.0
    assert parse_duration_s("30min", "x") == 1800.0
    assert parse_duration_s("90", "x") == 90.0
    assert parse_duration_s("3h10min", "x") == 11400.0
    for bad in ("soon", "3h10", "", "-5"):
        with pytest.raises(InputError, match="x: "):
            parse_duration_s(bad, "x")
    assert Breakdown.parse("r2@2h+30min") == Breakdown("r2", 7200.0, 1800.0)
    for bad in ("r2", "@2h", "r2@soon", "r2@2h+"):
        with pytest.raises(InputError, match="--down"):
            Breakdown.parse(bad)
    with pytest.raises(InputError, match="--pick-failure must be a probability"):
        FieldModel(pick_failure=1.5)
    with pytest.raises(InputError, match="--retries"):
        FieldModel(retries=-1)
    with pytest.raises(InputError, match="unknown robot"):
        simulate_plan(two.data, FieldModel(down=(Breakdown("r9", 1.0),)))
    out = tmp_path / "e.jsonl"
    run_simulate(two.folder, out, FieldModel(seed=1))
    first = out.read_bytes()
    with pytest.raises(InputError, match="exists"):
        run_simulate(two.folder, out, FieldModel(seed=2))
    assert out.read_bytes() == first
    assert [p.name for p in tmp_path.iterdir()] == ["e.jsonl"]
