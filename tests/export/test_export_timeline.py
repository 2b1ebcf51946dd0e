"""The timed plan: hand-checked times and positions, and the shape of a planned block."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from export_plans import HAND_PICKS, hand_plan, write_folder

from orchard.errors import InputError
from orchard.export.timeline import at, read_timeline, sample_times


def test_hand_plan_times(hand_dir: Path) -> None:
    tl = read_timeline(hand_dir)
    (r,) = tl.robots
    assert tl.makespan_s == 27.0
    assert [s.move_end_s for s in r.steps] == [4.0, 22.0]
    np.testing.assert_allclose(r.steps[0].vertex_s, [0.0, 2.0, 4.0])
    assert r.steps[0].drive.tolist() == [True, False]
    got = {p.apple.removeprefix("t0-"): (p.reach_s, p.done_s) for p in r.picks}
    assert got.keys() == HAND_PICKS.keys()
    for apple, (reach, done) in HAND_PICKS.items():
        assert got[apple] == pytest.approx((reach, done))
    assert r.waits == ((14.0, 20.0),)
    assert tl.unreachable == ("t0-a3",)
    assert not tl.continuation


def test_hand_plan_positions(hand_dir: Path) -> None:
    (r,) = read_timeline(hand_dir).robots
    t = np.array([0.0, 1.0, 2.0, 3.0, 5.0, 6.5, 14.0, 17.0, 21.0, 30.0])
    np.testing.assert_allclose(
        at(r.shoulder, t),
        [[0, 0, 1], [1, 0, 1], [2, 0, 1], [2, 0.5, 1], [2, 1, 1], [2, 1, 1], [2, 1, 1],
         [2, 1, 1], [2, 1, 1.5], [2, 1, 2]],
        atol=1e-12,
    )  # fmt: skip
    np.testing.assert_allclose(
        at(r.base, [0.0, 1.0, 2.0, 30.0]), [[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 0, 0]]
    )
    # the arm tip: at a0 from 5 s to 8 s, half way to a1 at 8.5 s
    np.testing.assert_allclose(at(r.tip, [5.0, 8.0, 8.5]), [[2, 1.5, 1], [2, 1.5, 1], [2, 1.75, 1]])
    t = sample_times(r, 27.0, 1.0)
    assert t[0] == 0.0 and t[-1] == 27.0 and np.all(np.diff(t) > 0)
    assert not np.any((t > 14.0) & (t < 20.0))  # nothing to sample while it waits


def test_block_timeline_matches_plan(block_dir: Path, block: dict) -> None:
    tl = read_timeline(block_dir)
    assert len(tl.robots) == len(block["robots"]) == 2
    assert tl.makespan_s == block["metrics"]["makespan_s"]
    for r, plan_r in zip(tl.robots, block["robots"], strict=True):
        assert len(r.steps) == len(plan_r["route"])
        for s, ps in zip(r.steps, plan_r["route"], strict=True):
            np.testing.assert_allclose(s.path[0], ps["move"]["path"][0])
            drive = np.linalg.norm(np.diff(s.path, axis=0), axis=1)[s.drive].sum()
            assert drive == pytest.approx(ps["move"].get("drive_m", 0.0), abs=1e-6)
            assert all(
                ps["start_s"] <= p.reach_s <= p.done_s <= ps["end_s"] + 1e-9 for p in s.picks
            )
        # the shoulder is where the plan says at every step's end: its zone's centre
        ends = np.array([ps["end_s"] for ps in plan_r["route"]])
        centers = np.array([ps["move"]["path"][-1] for ps in plan_r["route"]])
        np.testing.assert_allclose(at(r.shoulder, ends), centers, atol=1e-9)


def test_continuation_past(continuation_dir: Path) -> None:
    tl = read_timeline(continuation_dir)
    assert tl.continuation and tl.at_s is not None
    assert {d.event for d in tl.done} == {"picked", "missing"}
    assert all(w[0] >= tl.at_s for r in tl.robots for w in r.waits)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: p["robots"][0]["route"][0]["picks"].append("t9-a9"), "unknown apple 't9-a9'"),
        (lambda p: p["robots"][0]["route"][1].update(start_s=1.0), "times go backwards"),
        (lambda p: p["robots"][0]["route"][0].pop("picks"), "has no 'picks'"),
        (lambda p: p["robots"][0].update(pick_s=float("nan")), "finite"),
        (
            lambda p: p.update(
                done=[{"apple": "t0-a0", "robot": "r0", "t_s": 0.0, "event": "picked"}]
            ),
            "parent.at_s",
        ),
        (lambda p: p.update(done=[{"apple": "t0-a0"}]), "has no 'robot'"),
    ],
)
def test_bad_plans(tmp_path: Path, change, message: str) -> None:
    plan = hand_plan()
    change(plan)
    folder = write_folder(plan, tmp_path / "p")
    with pytest.raises(InputError, match=message) as err:
        read_timeline(folder)
    assert "plan.json" in str(err.value) and "\n" not in str(err.value)


def test_not_a_plan_folder(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such plan folder"):
        read_timeline(tmp_path / "missing")
    with pytest.raises(InputError, match="plan.json is missing"):
        read_timeline(tmp_path)
    (tmp_path / "plan.json").write_text(json.dumps([1, 2]))
    with pytest.raises(InputError, match="JSON object"):
        read_timeline(tmp_path)
