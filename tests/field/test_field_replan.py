"""The continuation of the hand-built plan: a failed apple, a found apple, a robot down."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from field_plans import Written, events_file

from orchard.errors import InputError
from orchard.field.replan import continuation
from orchard.field.run import run_replan
from orchard.validate import check_plan_folder

FOUND_XYZ = [0.0, -0.35, 1.6]


def _events(r1_up_s: float | None = None) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = [
        {"t_s": 5.0, "robot": "r1", "event": "down"},
        {"t_s": 10.0, "robot": "r0", "event": "picked", "apple": "t0-a1"},
        {"t_s": 15.0, "robot": "r0", "event": "failed", "apple": "t0-a3"},
        {"t_s": 20.0, "robot": "r0", "event": "picked", "apple": "t0-a2"},
        {
            "t_s": 21.0,
            "robot": "r0",
            "event": "found",
            "apple": "t0-n0",
            "tree": "t0",
            "xyz": FOUND_XYZ,
        },
    ]
    if r1_up_s is not None:
        rows.append({"t_s": r1_up_s, "robot": "r1", "event": "up"})
    return rows


def _picks(data: dict, robot: str) -> list[str]:
    entry = next(r for r in data["robots"] if r["id"] == robot)
    return [a for s in entry["route"] for a in s["picks"]]


def test_hand_checked_continuation(two: Written, tmp_path: Path) -> None:
    # The plan: r0 works t0 (one zone, t0-z0), r1 works t1 (t1-z0).
    assert _picks(two.data, "r0") == ["t0-a1", "t0-a3", "t0-a2", "t0-a0"]
    assert _picks(two.data, "r1") == ["t1-a1", "t1-a3", "t1-a2", "t1-a0"]
    events = events_file(tmp_path / "e.jsonl", _events())
    result = continuation(two.folder, events, 25.0, world=two.world)
    assert (result.patched, result.kept, result.rezoned) == (("t0",), ("t1",), ())
    c = result.data
    # Done by 25 s: the two picks. r1 is down for good: no route, kept down.
    assert c["done"] == [
        {"apple": "t0-a1", "robot": "r0", "t_s": 10.0, "event": "picked"},
        {"apple": "t0-a2", "robot": "r0", "t_s": 20.0, "event": "picked"},
    ]
    r1 = next(r for r in c["robots"] if r["id"] == "r1")
    assert r1["route"] == [] and r1["down"] == [5.0, None] and r1["finish_s"] == 25.0
    # r0 picks everything else: the failed t0-a3, the untouched t0-a0, the found t0-n0
    # and all of r1's tree t1.
    assert sorted(_picks(c, "r0")) == sorted(
        ["t0-a0", "t0-a3", "t0-n0", "t1-a0", "t1-a1", "t1-a2", "t1-a3"]
    )
    assert c["unreachable"] == []
    # t0 changed: its zone keeps its centre, loses the picked apples, gains the found one.
    assert [z["apples"] for z in c["zones"] if z["tree"] == "t0"] == [["t0-a0", "t0-a3", "t0-n0"]]
    assert [z["center"] for z in c["zones"] if z["tree"] == "t0"] == [
        z["center"] for z in two.data["zones"] if z["tree"] == "t0"
    ]
    # t1 had no event: it keeps its zone and pick order.
    t1 = [z for z in c["zones"] if z["tree"] == "t1"]
    assert t1 == [z for z in two.data["zones"] if z["tree"] == "t1"]
    r0 = next(r for r in c["robots"] if r["id"] == "r0")
    t1_steps = [s for s in r0["route"] if s["zone"] == "t1-z0"]
    assert [s["picks"] for s in t1_steps] == [["t1-a1", "t1-a3", "t1-a2", "t1-a0"]]
    # r0 stood at the centre of t0-z0 (its last pick's zone) at 25 s; it starts there.
    t0_z0 = next(z for z in two.data["zones"] if z["id"] == "t0-z0")
    assert r0["depot"] == t0_z0["center"] == r0["lead_in"][0]
    assert r0["route"][0]["start_s"] >= 25.0
    # The apples: the parent's and the found one.
    assert [a["id"] for a in c["apples"]] == [a["id"] for a in two.data["apples"]] + ["t0-n0"]
    assert c["apples"][-1]["xyz"] == FOUND_XYZ
    assert c["parent"]["at_s"] == 25.0


def test_continuation_validates_and_is_deterministic(two: Written, tmp_path: Path) -> None:
    events = events_file(tmp_path / "e.jsonl", _events(r1_up_s=60.0))
    a = run_replan(two.folder, events, 25.0, tmp_path / "a", world=two.world, pictures=False)
    b = run_replan(two.folder, events, 25.0, tmp_path / "b", world=two.world, pictures=False)
    text = (a.out_dir / "plan.json").read_bytes()
    assert text == (b.out_dir / "plan.json").read_bytes()
    report = check_plan_folder(a.out_dir, parent_dir=two.folder)
    assert report.findings == []
    data = json.loads(text)
    r1 = next(r for r in data["robots"] if r["id"] == "r1")
    assert all(s["start_s"] >= 60.0 for s in r1["route"])
    assert (a.out_dir / "events.jsonl").read_bytes() == events.read_bytes()
    # the parent's obstacle file, byte for byte, under the digest the parent recorded
    parent = json.loads((two.folder / "plan.json").read_text(encoding="utf-8"))
    digest = hashlib.sha256((a.out_dir / "obstacles.ply").read_bytes()).hexdigest()
    assert data["obstacles_sha256"] == parent["obstacles_sha256"] == digest


def test_continuation_of_a_continuation(two: Written, tmp_path: Path) -> None:
    first = events_file(tmp_path / "e1.jsonl", _events())
    one = run_replan(two.folder, first, 25.0, tmp_path / "one", world=two.world, pictures=False)
    data = json.loads((one.out_dir / "plan.json").read_text(encoding="utf-8"))
    r0 = next(r for r in data["robots"] if r["id"] == "r0")
    step = r0["route"][0]
    t = step["start_s"] + step["move"]["time_s"] + 1.0
    rows = [
        {"t_s": t, "robot": "r0", "event": "picked", "apple": step["picks"][0]},
        {"t_s": t + 1.0, "robot": "r0", "event": "missing", "apple": step["picks"][1]},
    ]
    second = events_file(tmp_path / "e2.jsonl", rows)
    two_dir = tmp_path / "two"
    run_replan(one.out_dir, second, t + 2.0, two_dir, world=two.world, pictures=False)
    assert check_plan_folder(two_dir).findings == []  # parent "one" found beside it
    again = json.loads((two_dir / "plan.json").read_text(encoding="utf-8"))
    assert [d["apple"] for d in again["done"]] == ["t0-a1", "t0-a2", *step["picks"][:2]]
    assert next(r for r in again["robots"] if r["id"] == "r1")["route"] == []
    # The parent changed: the validator says so.
    (one.out_dir / "plan.json").write_text(
        json.dumps({**data, "seed": 99}, indent=1) + "\n", encoding="utf-8"
    )
    kinds = {f.kind for f in check_plan_folder(two_dir).findings}
    assert "parent" in kinds


def test_events_for_a_down_robot_of_the_plan_are_refused(two: Written, tmp_path: Path) -> None:
    first = events_file(tmp_path / "e1.jsonl", _events())
    one = run_replan(two.folder, first, 25.0, tmp_path / "one", world=two.world, pictures=False)
    bad = events_file(
        tmp_path / "e2.jsonl", [{"t_s": 30.0, "robot": "r1", "event": "picked", "apple": "t1-a1"}]
    )
    with pytest.raises(InputError, match="line 1: robot 'r1' reports 'picked' but is down"):
        continuation(one.out_dir, bad, 40.0, world=two.world)


def test_replan_refuses_a_foreign_folder(two: Written, tmp_path: Path) -> None:
    events = events_file(tmp_path / "e.jsonl", _events())
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("keep me", encoding="utf-8")
    with pytest.raises(InputError, match="orchard did not write"):
        run_replan(two.folder, events, 25.0, user, world=two.world, pictures=False)
    assert (user / "notes.txt").read_text(encoding="utf-8") == "keep me"
    with pytest.raises(InputError, match="before the plan starts|must be a time"):
        run_replan(two.folder, events, -1.0, tmp_path / "x", world=two.world, pictures=False)
    assert not (tmp_path / "x").exists()


def _mutated(src: Path, dst: Path, change) -> Path:  # type: ignore[no-untyped-def]
    shutil.copytree(src, dst)
    data = json.loads((dst / "plan.json").read_text(encoding="utf-8"))
    change(data)
    (dst / "plan.json").write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    return dst


def test_validator_catches_broken_continuations(two: Written, tmp_path: Path) -> None:
    events = events_file(tmp_path / "e.jsonl", _events(r1_up_s=60.0))
    good = run_replan(two.folder, events, 25.0, tmp_path / "c", world=two.world, pictures=False)

    def drop_done(d: dict) -> None:
        d["done"].pop()

    def pick_again(d: dict) -> None:
        d["done"].append({"apple": "t0-a0", "robot": "r0", "t_s": 1.0, "event": "picked"})

    def early(d: dict) -> None:
        d["parent"]["at_s"] = 1e5

    def while_down(d: dict) -> None:
        r1 = next(r for r in d["robots"] if r["id"] == "r1")
        r0 = next(r for r in d["robots"] if r["id"] == "r0")
        r1["route"], r0["route"] = r0["route"], r1["route"]
        r1["finish_s"], r0["finish_s"] = r0["finish_s"], r1["finish_s"]

    cases = {
        "drop": (drop_done, "done"),
        "again": (pick_again, "done"),
        "early": (early, "timing"),
        "down": (while_down, "down"),
    }

    def down_garbled(d: dict) -> None:  # a "down" carried over, mangled by hand
        d["robots"][0]["down"] = [600.0, "soon"]

    cases["garbled down"] = (down_garbled, "format")
    for name, (change, kind) in cases.items():
        folder = _mutated(good.out_dir, tmp_path / name, change)
        kinds = {f.kind for f in check_plan_folder(folder, parent_dir=two.folder).findings}
        assert kind in kinds, name
    # a parent folder whose plan.json has the recorded sha256 but is no plan: a finding
    fake = tmp_path / "fake-parent"
    fake.mkdir()
    (fake / "plan.json").write_text('{"robots": []}', encoding="utf-8")
    forged = hashlib.sha256(b'{"robots": []}').hexdigest()

    def forge(d: dict) -> None:
        d["parent"]["plan_sha256"] = forged

    folder = _mutated(good.out_dir, tmp_path / "forged", forge)
    found = check_plan_folder(folder, parent_dir=fake).findings
    assert [(f.kind, f.message[:23]) for f in found if f.kind == "parent"] == [
        ("parent", "plan.json is not a plan")
    ]
    (tmp_path / "tampered").mkdir()
    folder = _mutated(good.out_dir, tmp_path / "tampered" / "c", lambda d: None)
    (folder / "events.jsonl").write_text("", encoding="utf-8")
    kinds = {f.kind for f in check_plan_folder(folder).findings}
    assert {"events", "done"} <= kinds


def test_full_rezoning_plans_the_changed_tree_again(two: Written, tmp_path: Path) -> None:
    events = events_file(tmp_path / "e.jsonl", _events())
    result = continuation(two.folder, events, 25.0, world=two.world, rezone="changed")
    assert (result.patched, result.kept, result.rezoned) == ((), ("t1",), ("t0",))
    picks = sorted(_picks(result.data, "r0"))
    assert picks == sorted(["t0-a0", "t0-a3", "t0-n0", "t1-a0", "t1-a1", "t1-a2", "t1-a3"])
    folder = tmp_path / "full"
    run_replan(two.folder, events, 25.0, folder, world=two.world, pictures=False, rezone="changed")
    assert check_plan_folder(folder, parent_dir=two.folder).findings == []


def test_replanning_everything_from_scratch(two: Written, tmp_path: Path) -> None:
    events = events_file(tmp_path / "e.jsonl", _events())
    result = continuation(two.folder, events, 25.0, world=two.world, rezone="all")
    assert (result.patched, result.kept, result.rezoned) == ((), (), ("t0", "t1"))
    with pytest.raises(InputError, match="rezone must be one of"):
        continuation(two.folder, events, 25.0, world=two.world, rezone="some")


def test_gantt_of_a_continuation_greys_the_past(two: Written, tmp_path: Path) -> None:
    from PIL import Image

    from orchard.report.gantt import draw_gantt

    events = events_file(tmp_path / "e.jsonl", _events())
    data = continuation(two.folder, events, 25.0, world=two.world).data
    png = draw_gantt(data, tmp_path / "g.png", past=two.data)
    pixels = np.asarray(Image.open(png).convert("RGB"))
    grey = int((pixels == np.array([199, 199, 199])).all(axis=2).sum())  # PAST_RGBA
    plain = draw_gantt(data, tmp_path / "plain.png")
    plain_px = np.asarray(Image.open(plain).convert("RGB"))
    assert grey > int((plain_px == [199, 199, 199]).all(axis=2).sum()) + 1000


def test_a_breakdown_after_t_was_not_known(two: Written, tmp_path: Path) -> None:
    rows = [*_events(), {"t_s": 40.0, "robot": "r0", "event": "down"}]
    events = events_file(tmp_path / "e.jsonl", rows)
    folder = tmp_path / "c"
    run_replan(two.folder, events, 25.0, folder, world=two.world, pictures=False)
    data = json.loads((folder / "plan.json").read_text(encoding="utf-8"))
    r0 = next(r for r in data["robots"] if r["id"] == "r0")
    assert r0["finish_s"] > 40.0 and "down" not in r0  # r0 works on past 40 s
    assert check_plan_folder(folder, parent_dir=two.folder).findings == []


def test_a_found_apple_no_zone_reaches_sends_its_tree_to_the_tree_stage(
    two: Written, tmp_path: Path
) -> None:
    rows = _events()
    rows[-1] = {**rows[-1], "xyz": [0.7, -0.6, 0.4]}  # 1.5 m from t0-z0's centre
    events = events_file(tmp_path / "e.jsonl", rows)
    result = continuation(two.folder, events, 25.0, world=two.world)
    assert (result.patched, result.kept, result.rezoned) == ((), ("t1",), ("t0",))
    listed = _picks(result.data, "r0") + [u["apple"] for u in result.data["unreachable"]]
    assert sorted(a for a in listed if a.startswith("t0")) == ["t0-a0", "t0-a3", "t0-n0"]


def test_every_robot_down_for_good(two: Written, tmp_path: Path) -> None:
    rows = [*_events()[:4], {"t_s": 22.0, "robot": "r0", "event": "down"}]
    events = events_file(tmp_path / "e.jsonl", rows)
    folder = tmp_path / "c"
    run_replan(two.folder, events, 25.0, folder, world=two.world, pictures=False)
    data = json.loads((folder / "plan.json").read_text(encoding="utf-8"))
    assert all(r["route"] == [] and r["finish_s"] == 25.0 for r in data["robots"])
    assert sorted(u["apple"] for u in data["unreachable"]) == sorted(
        ["t0-a0", "t0-a3", "t1-a0", "t1-a1", "t1-a2", "t1-a3"]
    )
    assert {u["reason"] for u in data["unreachable"]} == {
        "no robot can work: every robot is down for good"
    }
    assert check_plan_folder(folder, parent_dir=two.folder).findings == []


def test_a_world_turned_from_x_is_replanned_in_its_rows_frame(two: Written, tmp_path: Path) -> None:
    """The same two trees with their row 35 degrees from x, 400 km out: the same
    continuation, its points turned, its found apple where the event put it, valid."""
    from orchard.fleet import load_robot
    from orchard.output import write_plan
    from orchard.params import PlanParams
    from orchard.plan.pipeline import plan_world
    from orchard.world.frame import RowFrame, in_world

    frame = RowFrame(35.0, np.array([400_000.0, 5_000_000.0]))
    world = in_world(two.world, frame)
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    folder = write_plan(plan, tmp_path / "turned", pictures=False)
    rows = _events()
    found = frame.to_world(np.array(FOUND_XYZ)).tolist()
    for e in rows:
        if e["event"] == "found":
            e["xyz"] = found
    turned_events = events_file(tmp_path / "t.jsonl", rows)
    plain = continuation(two.folder, events_file(tmp_path / "e.jsonl", _events()), 25.0,
                         world=two.world)  # fmt: skip
    result = continuation(folder, turned_events, 25.0, world=world)
    assert (result.patched, result.kept, result.rezoned) == (plain.patched, plain.kept, ())
    c, p = result.data, plain.data
    assert [_picks(c, r) for r in ("r0", "r1")] == [_picks(p, r) for r in ("r0", "r1")]
    assert c["world"]["row_frame"]["heading_deg"] == 35.0
    for mine, theirs in zip(c["zones"], p["zones"], strict=True):
        assert mine["apples"] == theirs["apples"]
        assert np.allclose(frame.to_frame(np.array(mine["center"])), theirs["center"], atol=1e-6)
    assert c["apples"][-1]["xyz"] == [round(v, 9) for v in found]  # the event's point
    out = run_replan(folder, turned_events, 25.0, tmp_path / "next", world=world, pictures=False)
    assert check_plan_folder(out.out_dir, parent_dir=folder).findings == []


def test_a_continuation_validated_without_its_parent_says_so(two: Written, tmp_path: Path) -> None:
    events = events_file(tmp_path / "e.jsonl", _events(r1_up_s=60.0))
    good = run_replan(two.folder, events, 25.0, tmp_path / "c", world=two.world, pictures=False)
    assert good.out_dir.parent != two.folder.parent  # the parent is not beside it
    alone = check_plan_folder(good.out_dir)
    assert alone.findings == [] and alone.parent_unchecked
    assert any(line.startswith("parent not checked") for line in alone.summary_lines())
    with_parent = check_plan_folder(good.out_dir, parent_dir=two.folder)
    assert not with_parent.parent_unchecked
