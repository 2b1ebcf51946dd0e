"""The Rerun recording, read back with rerun's own RRD reader and checked against the plan."""

from __future__ import annotations

import json
import re
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk as rc
from conftest import picks_of

from orchard.errors import InputError
from orchard.export.rerun_view import export_rerun


@pytest.fixture(scope="module")
def block_rrd(block_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return export_rerun(block_dir, tmp_path_factory.mktemp("rrd") / "block.rrd")


def _rows(rrd: Path) -> dict[str, dict[str, list[Any]]]:
    """Entity path -> column -> values, static and temporal rows together, in time order."""
    out: dict[str, dict[str, list[Any]]] = defaultdict(lambda: defaultdict(list))
    for chunk in rc.RrdReader(rrd).stream().collect().stream():
        batch = chunk.to_record_batch()
        # durations as seconds (to_pydict would need pandas for nanosecond durations)
        data = {}
        for name, column in zip(batch.schema.names, batch.columns, strict=True):
            if pa.types.is_duration(column.type):
                per_s = {"s": 1, "ms": 10**3, "us": 10**6, "ns": 10**9}[column.type.unit]
                ticks = column.cast(pa.int64()).to_pylist()
                data[name] = [None if t is None else t / per_s for t in ticks]
            else:
                data[name] = column.to_pylist()
        n = chunk.num_rows
        order = range(n)
        if "plan" in data:
            seconds = data["plan"]
            order = sorted(range(n), key=lambda i: seconds[i])
        for key, values in data.items():
            out[chunk.entity_path][key] += [values[i] for i in order]
    return out


def _apple_ids(points: list[Any], plan: dict[str, Any]) -> list[str]:
    """The plan apple at each point (Rerun keeps float32 positions: within 10 um)."""
    ids = [a["id"] for a in plan["apples"]]
    xyz = np.array([a["xyz"] for a in plan["apples"]])
    out = []
    for p in points:
        d = np.linalg.norm(xyz - np.asarray(p), axis=1)
        assert d.min() < 1e-5
        out.append(ids[int(d.argmin())])
    return out


def test_recording_matches_plan(block_rrd: Path, block: dict[str, Any]) -> None:
    rows = _rows(block_rrd)
    (recording,) = rc.RrdReader(block_rrd).recordings()
    assert recording.application_id == "orchard"
    assert re.fullmatch(r"orchard-sticks-[0-9a-f]{12}", recording.recording_id)
    makespan = block["metrics"]["makespan_s"]
    robots = {p.split("/")[3] for p in rows if p.startswith("/world/robots/")}
    assert robots == {r["id"] for r in block["robots"]}
    times = [t for cols in rows.values() for t in cols.get("plan", [])]
    assert min(times) == 0.0 and max(times) == pytest.approx(makespan, abs=1e-6)
    plan_picks = picks_of(block)
    for r in block["robots"]:
        root = f"/world/robots/{r['id']}"
        (strips,) = rows[f"{root}/route"]["LineStrips3D:strips"]
        assert len(strips) == len(r["route"])  # one route strip per step
        shoulder = rows[f"{root}/shoulder"]
        assert shoulder["plan"][-1] == pytest.approx(makespan, abs=1e-6)
        assert shoulder["Points3D:positions"][-1][0] == pytest.approx(
            r["route"][-1]["move"]["path"][-1], abs=1e-6
        )
        progress = rows[f"/progress/{r['id']}"]
        assert [v[0] for v in progress["Scalars:scalars"]] == list(
            range(len(plan_picks[r["id"]]) + 1)
        )
    # apples: one entity per zone; at 0 every picked apple is on a tree once, at the end none
    zones = {p: cols for p, cols in rows.items() if p.startswith("/world/apples/")}
    assert len(zones) == len(block["zones"])
    picked = [a for p in plan_picks.values() for a in p]
    first = _apple_ids([p for c in zones.values() for p in c["Points3D:positions"][0]], block)
    assert len(first) == len(set(first)) == len(picked)
    assert set(first) == set(picked)
    assert all(not c["Points3D:positions"][-1] for c in zones.values())
    assert sum(len(c["Points3D:positions"]) - 1 for c in zones.values()) == len(picked)


def test_block_stays_light(block_rrd: Path, block: dict[str, Any]) -> None:
    """No entity per apple: a fixed handful per robot and zone."""
    entities = set(_rows(block_rrd))
    assert len(entities) <= len(block["zones"]) + 6 * len(block["robots"]) + 8


def test_continuation_past_is_grey(continuation_dir: Path, tmp_path: Path) -> None:
    plan = json.loads((continuation_dir / "plan.json").read_text(encoding="utf-8"))
    rows = _rows(export_rerun(continuation_dir, tmp_path / "c.rrd"))
    picked = [d for d in plan["done"] if d["event"] == "picked"]
    missing = [d for d in plan["done"] if d["event"] == "missing"]
    (past,) = rows["/world/past/picked"]["Points3D:positions"]
    assert len(past) == len(picked)
    assert len(rows["/world/past/missing"]["Points3D:positions"][0]) == len(missing)
    (colors,) = rows["/world/past/picked"]["Points3D:colors"]
    rgb = {(c >> 24, (c >> 16) & 255, (c >> 8) & 255) for c in colors}
    assert all(r == g == b for r, g, b in rgb)  # greyed out
    assert set(_apple_ids(past, plan)) == {d["apple"] for d in picked}
    starts = [c["Points3D:positions"][0] for p, c in rows.items() if p.startswith("/world/apples/")]
    on_trees = _apple_ids([p for start in starts for p in start], plan)
    assert sorted(on_trees) == sorted(a for p in picks_of(plan).values() for a in p)


def test_refuses_a_file_it_did_not_write(hand_dir: Path, tmp_path: Path) -> None:
    theirs = tmp_path / "theirs.rrd"
    theirs.write_bytes(b"mine")
    with pytest.raises(InputError, match="orchard did not write it"):
        export_rerun(hand_dir, theirs)
    assert theirs.read_bytes() == b"mine"
    ours = export_rerun(hand_dir, tmp_path / "ours.rrd")
    assert export_rerun(hand_dir, ours) == ours
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ours.rrd", "theirs.rrd"]


def test_view_streams_to_a_spawned_viewer(
    hand_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without --save the recording goes to a spawned viewer (here: a file instead)."""
    import rerun as rr

    from orchard.export.rerun_view import view

    spawned = []

    def spawn(self: Any, **kwargs: Any) -> None:
        spawned.append(kwargs)
        self.save(tmp_path / "viewer.rrd", default_blueprint=kwargs["default_blueprint"])

    monkeypatch.setattr(rr.RecordingStream, "spawn", spawn)
    view(hand_dir)
    assert len(spawned) == 1 and spawned[0]["default_blueprint"] is not None
    rows = _rows(tmp_path / "viewer.rrd")
    assert rows["/world/robots/r0/shoulder"]["plan"][-1] == 27.0
    (blueprint,) = rc.RrdReader(tmp_path / "viewer.rrd").blueprints()
    assert blueprint.application_id == "orchard"
