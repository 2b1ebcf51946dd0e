"""The events file: good lines read back, every bad event refused with its line number."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from field_plans import Written, events_file

from orchard.errors import InputError
from orchard.field.events import Event, events_text, read_events

FOUND = {"event": "found", "apple": "t0-n0", "tree": "t0", "xyz": [0.0, -0.35, 1.6]}


def _line(t: float, robot: str, event: str, **extra: object) -> dict[str, object]:
    return {"t_s": t, "robot": robot, "event": event, **extra}


def test_good_events_read_back(two: Written, tmp_path: Path) -> None:
    rows = [
        _line(1.0, "r0", "picked", apple="t0-a1"),
        _line(2.0, "r0", "failed", apple="t0-a3"),
        _line(2.0, "r1", "down"),
        {"t_s": 3.0, "robot": "r0", **FOUND},
        _line(4.0, "r0", "picked", apple="t0-n0"),
        _line(5.0, "r1", "up"),
        _line(6.0, "r1", "missing", apple="t1-a0"),
    ]
    path = events_file(tmp_path / "e.jsonl", rows)
    events = read_events(path, two.data)
    assert [e.event for e in events] == [r["event"] for r in rows]
    assert events[3] == Event(3.0, "r0", "found", "t0-n0", "t0", (0.0, -0.35, 1.6), line=4)
    assert [json.loads(x) for x in events_text(events).splitlines()] == rows


BAD = [
    ([_line(1.0, "r0", "picked", apple="t9-a1")], 1, "unknown apple 't9-a1'"),
    ([_line(1.0, "r7", "picked", apple="t0-a1")], 1, "unknown robot 'r7'"),
    (
        [_line(5.0, "r0", "picked", apple="t0-a1"), _line(4.0, "r0", "failed", apple="t0-a2")],
        2,
        "time goes backwards",
    ),
    (
        [_line(1.0, "r1", "down"), _line(2.0, "r1", "picked", apple="t1-a1")],
        2,
        "reports 'picked' while down",
    ),
    (
        [_line(1.0, "r0", "picked", apple="t0-a1"), _line(2.0, "r0", "picked", apple="t0-a1")],
        2,
        "already off the tree",
    ),
    ([_line(1.0, "r0", "up")], 1, "comes up but is not down"),
    ([{"t_s": 1.0, "robot": "r0", **FOUND, "apple": "t0-a1"}], 1, "is not new"),
    ([{"t_s": 1.0, "robot": "r0", **FOUND, "tree": "t5"}], 1, "unknown tree 't5'"),
    ([{"t_s": 1.0, "robot": "r0", **FOUND, "xyz": [50.0, 0.0, 1.0]}], 1, "more than 10 m"),
    ([_line(-1.0, "r0", "down")], 1, "t_s must be"),
    ([_line(1.0, "r0", "dropped", apple="t0-a1")], 1, "event must be one of"),
    ([_line(1.0, "r0", "picked")], 1, "has no 'apple'"),
    ([_line(1.0, "r0", "down", apple="t0-a1")], 1, "unknown field(s)"),
]


@pytest.mark.parametrize(("rows", "line", "message"), BAD)
def test_bad_events_name_their_line(
    two: Written, tmp_path: Path, rows: list[dict[str, object]], line: int, message: str
) -> None:
    path = events_file(tmp_path / "e.jsonl", rows)
    with pytest.raises(InputError) as err:
        read_events(path, two.data)
    text = str(err.value)
    assert text.startswith(f"{path}: line {line}: ")
    assert message in text
    assert "\n" not in text


def test_not_json_and_not_an_object(two: Written, tmp_path: Path) -> None:
    path = tmp_path / "e.jsonl"
    path.write_text('{"t_s": 1.0, "robot": "r0", "event": "down"}\n\n{nope\n', encoding="utf-8")
    with pytest.raises(InputError, match=r"line 3: not JSON"):
        read_events(path, two.data)
    path.write_text("[1, 2]\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"line 1: an event must be a JSON object"):
        read_events(path, two.data)
    path.write_text('{"t_s": NaN, "robot": "r0", "event": "down"}\n', encoding="utf-8")
    with pytest.raises(InputError, match=r"line 1: t_s must be"):
        read_events(path, two.data)


def test_missing_file(two: Written, tmp_path: Path) -> None:
    with pytest.raises(InputError, match="events file not found"):
        read_events(tmp_path / "nope.jsonl", two.data)


def test_a_found_apple_is_near_its_tree_however_long_the_tree(two: Written, tmp_path: Path) -> None:
    """A hedge given whole is one tree 24 m long: an apple found 11 m from its base but
    beside its apples is on it; one 11 m beyond its last apple is not."""
    import copy

    plan = copy.deepcopy(two.data)
    plan["apples"] = [a for a in plan["apples"] if a["tree"] == "t0"]
    base = plan["world"]["tree_list"][0]["base"]
    far = {"id": "t0-a9", "tree": "t0", "xyz": [base[0] + 12.0, base[1], 1.5]}
    plan["apples"].append(far)  # the tree's east end, 12 m from its base
    beside = [base[0] + 11.0, base[1] + 0.1, 1.5]
    ok = events_file(tmp_path / "ok.jsonl", [{"t_s": 1.0, "robot": "r0", **FOUND, "xyz": beside}])
    (event,) = read_events(ok, plan)
    assert event.xyz == tuple(beside)
    beyond = [base[0] + 23.0, base[1], 1.5]
    bad = events_file(tmp_path / "no.jsonl", [{"t_s": 1.0, "robot": "r0", **FOUND, "xyz": beyond}])
    with pytest.raises(InputError, match=r"lies 11\.0 m from tree 't0' \(its base and apples"):
        read_events(bad, plan)
