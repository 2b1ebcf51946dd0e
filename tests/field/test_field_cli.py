"""``orchard simulate``, ``replan`` and ``validate`` end to end on a one-tree world file."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

WORLD = """name = "one-tree"
seed = 1

[orchard]
rows = 1
trees_per_row = 1
row_spacing_m = 3.5
tree_spacing_m = 1.0
form = "tall-spindle"
"""


def test_simulate_replan_validate(cli: Callable[..., Any], tmp_path: Path) -> None:
    world = tmp_path / "one-tree.toml"
    world.write_text(WORLD, encoding="utf-8")
    plan = tmp_path / "plan"
    assert cli("plan", str(world), "--fleet", "2", "--out", str(plan), "--quiet").code == 0
    events = tmp_path / "e.jsonl"
    argv = ["simulate", str(plan), "--out", str(events), "--pick-failure", "0.2"]
    argv += ["--retries", "1", "--found", "0.05", "--down", "r1@5min", "--seed", "3"]
    run = cli(*argv)
    assert run.code == 0, run.err
    assert run.out.startswith("wrote ")
    again = tmp_path / "e2.jsonl"
    assert cli(*argv[:3], str(again), *argv[4:]).code == 0
    assert again.read_bytes() == events.read_bytes()
    new = tmp_path / "next"
    run = cli(
        "replan",
        str(plan),
        "--events",
        str(events),
        "--at",
        "10min",
        "--out",
        str(new),
        "--world",
        str(world),
        "--no-pictures",
    )
    assert run.code == 0, run.err
    run = cli("validate", str(new))
    assert run.code == 0, run.out + run.err
    data = json.loads((new / "plan.json").read_text(encoding="utf-8"))
    assert data["parent"]["at_s"] == 600.0 and data["parent"]["folder"] == "plan"
    # Bad input: one line naming the file and the line, exit 2, nothing written.
    bad = tmp_path / "bad.jsonl"
    lines = events.read_text(encoding="utf-8").splitlines()
    bad.write_text("\n".join([lines[1], lines[0], *lines[2:]]) + "\n", encoding="utf-8")
    out = tmp_path / "never"
    run = cli(
        "replan",
        str(plan),
        "--events",
        str(bad),
        "--at",
        "10min",
        "--out",
        str(out),
        "--world",
        str(world),
    )
    assert run.code == 2 and len(run.err_lines) == 1
    assert f"{bad}: line 2: time goes backwards" in run.err
    assert not out.exists()
    run = cli("replan", str(plan), "--events", str(events), "--at", "soon", "--out", str(out))
    assert run.code == 2 and "--at" in run.err
    run = cli("validate", str(new), "--parent", str(tmp_path / "nowhere"))
    assert run.code == 2
