"""Same inputs and seed => the same plan.json bytes, also across fresh processes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from plan_worlds import block_plan_json, stick_block

from orchard.validate import validate_plan_data
from orchard.world import obstacles_mesh

SCRIPT = Path(__file__).with_name("plan_worlds.py")


def plan_in_fresh_processes(seed: int, hash_seeds: tuple[str, ...]) -> list[bytes]:
    """plan.json of the 2 x 2 block from new interpreters (run at once, each with its own
    hash seed so that no set or dict order can leak into the plan)."""
    procs = [
        subprocess.Popen(
            [sys.executable, str(SCRIPT), str(seed)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env={**os.environ, "PYTHONHASHSEED": h},
        )
        for h in hash_seeds
    ]
    outputs = []
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err.decode()
        outputs.append(out)
    return outputs


@pytest.fixture(scope="module")
def seed0_runs() -> tuple[bytes, bytes]:
    first, second = plan_in_fresh_processes(0, ("1", "12345"))
    return first, second


def test_same_seed_same_bytes_in_separate_processes(seed0_runs: tuple[bytes, bytes]) -> None:
    first, second = seed0_runs
    assert first.startswith(b"{") and len(first) > 1000
    assert first == second


def test_in_process_plan_matches_fresh_processes(seed0_runs: tuple[bytes, bytes]) -> None:
    assert block_plan_json(0).encode() == seed0_runs[0]


def test_other_seed_still_gives_a_valid_plan(seed0_runs: tuple[bytes, bytes]) -> None:
    import json

    other = block_plan_json(1)
    plan = json.loads(other)
    assert plan["seed"] == 1
    assert other.encode() != seed0_runs[0]  # at least the seed field differs
    assert validate_plan_data(plan, obstacles_mesh(stick_block())) == []
