"""Plan folders the exporter tests read: hand-made, planned, and a continuation."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from export_plans import continuation, hand_plan, write_block_plan, write_folder

from orchard.fleet.robot import Robot


@pytest.fixture(scope="session")
def hand_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_folder(hand_plan(), tmp_path_factory.mktemp("hand") / "plan")


@pytest.fixture(scope="session")
def block_dir(tmp_path_factory: pytest.TempPathFactory, ur5: Robot) -> Path:
    return write_block_plan(ur5, tmp_path_factory.mktemp("block") / "plan")


@pytest.fixture(scope="session")
def block(block_dir: Path) -> dict[str, Any]:
    return json.loads((block_dir / "plan.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="session")
def continuation_dir(tmp_path_factory: pytest.TempPathFactory, block_dir: Path) -> Path:
    plan = json.loads((block_dir / "plan.json").read_text(encoding="utf-8"))
    folder = tmp_path_factory.mktemp("continuation") / "plan"
    folder.mkdir()
    (folder / "plan.json").write_text(json.dumps(continuation(plan)), encoding="utf-8")
    (folder / "obstacles.ply").write_bytes((block_dir / "obstacles.ply").read_bytes())
    return folder


def picks_of(plan: dict[str, Any]) -> dict[str, list[str]]:
    """Robot id -> the apples it picks, in order."""
    return {r["id"]: [a for s in r["route"] for a in s["picks"]] for r in plan["robots"]}
