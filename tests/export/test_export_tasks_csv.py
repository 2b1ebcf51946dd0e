"""Per-robot task CSVs, read back with the standard csv reader and checked against the plan."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import pytest
from conftest import picks_of
from export_plans import HAND_PICKS

from orchard.errors import InputError
from orchard.export import export_plan
from orchard.export.tasks_csv import COLUMNS


def _read(folder: Path) -> dict[str, list[dict[str, str]]]:
    out = {}
    for path in sorted(folder.glob("*.csv")):
        with path.open(encoding="utf-8", newline="") as f:
            reader = csv.DictReader(f)
            assert tuple(reader.fieldnames or ()) == COLUMNS
            out[path.stem] = list(reader)
    return out


def test_hand_plan_rows(hand_dir: Path, tmp_path: Path) -> None:
    (written,) = export_plan(hand_dir, tasks=tmp_path / "tasks")
    rows = _read(written)["r0"]
    assert [(r["step"], r["zone"], r["pick"], r["apple"]) for r in rows] == [
        ("0", "t0-z0", "1", "t0-a0"),
        ("0", "t0-z0", "2", "t0-a1"),
        ("1", "t0-z1", "1", "t0-a2"),
    ]
    first = rows[0]
    assert (first["base_x_m"], first["base_y_m"]) == ("2.000000", "0.000000")
    assert [first[f"shoulder_{c}_m"] for c in "xyz"] == ["2.000000", "1.000000", "1.000000"]
    assert [first[f"apple_{c}_m"] for c in "xyz"] == ["2.000000", "1.500000", "1.000000"]
    assert (first["step_start_s"], first["step_end_s"]) == ("0.000000", "14.000000")
    # a pick starts when the arm leaves for the apple: at the move's end, then at the last pick
    starts = [float(r["pick_start_s"]) for r in rows]
    ends = [float(r["pick_end_s"]) for r in rows]
    assert starts == [4.0, 8.0, 22.0]
    assert ends == [HAND_PICKS[a][1] for a in ("a0", "a1", "a2")]


def test_block_tasks_match_plan(block_dir: Path, block: dict[str, Any], tmp_path: Path) -> None:
    (written,) = export_plan(block_dir, tasks=tmp_path / "tasks")
    files = _read(written)
    assert sorted(files) == sorted(r["id"] for r in block["robots"])
    picked = [r["apple"] for rows in files.values() for r in rows]
    assert len(picked) == len(set(picked))  # every picked apple once
    plan_picks = picks_of(block)
    for r in block["robots"]:
        rows = files[r["id"]]
        assert [row["apple"] for row in rows] == plan_picks[r["id"]]
        assert len({row["step"] for row in rows}) == len(r["route"])
        assert float(rows[0]["step_start_s"]) == pytest.approx(r["route"][0]["start_s"], abs=1e-6)
        assert float(rows[-1]["step_end_s"]) == pytest.approx(r["finish_s"], abs=1e-6)
        assert all(float(row["pick_end_s"]) <= float(row["step_end_s"]) for row in rows)
    assert max(float(row["step_end_s"]) for rows in files.values() for row in rows) == (
        pytest.approx(block["metrics"]["makespan_s"], abs=1e-6)
    )


def test_same_plan_same_bytes(block_dir: Path, tmp_path: Path) -> None:
    a = export_plan(block_dir, tasks=tmp_path / "a")[0]
    b = export_plan(block_dir, tasks=tmp_path / "b")[0]
    for path in a.glob("*.csv"):
        assert path.read_bytes() == (b / path.name).read_bytes()


def test_task_folder_rules(hand_dir: Path, tmp_path: Path) -> None:
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="--tasks .* orchard did not write"):
        export_plan(hand_dir, tasks=theirs)
    assert sorted(p.name for p in theirs.iterdir()) == ["notes.txt"]
    with pytest.raises(InputError, match="holds a plan"):
        export_plan(hand_dir, tasks=hand_dir)
    ours = export_plan(hand_dir, tasks=tmp_path / "ours")[0]
    assert export_plan(hand_dir, tasks=ours) == [ours]  # orchard's own folder: replaced
