"""The one good plan every validator test starts from (planned once per session)."""

from __future__ import annotations

import json

import pytest
from validate_world import GoodPlan, block, write_good_plan

from orchard.fleet.robot import Robot
from orchard.world.export import read_obstacles


@pytest.fixture(scope="session")
def good(tmp_path_factory: pytest.TempPathFactory, ur5: Robot) -> GoodPlan:
    world = block()
    folder = write_good_plan(world, ur5, tmp_path_factory.mktemp("good") / "plan")
    data = json.loads((folder / "plan.json").read_text(encoding="utf-8"))
    return GoodPlan(folder, world, data, read_obstacles(folder / "obstacles.ply"))
