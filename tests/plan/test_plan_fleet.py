"""Several robots in one block: safe distances, every side of every tree worked once."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from plan_worlds import stick_block

from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_to_dict
from orchard.validate import validate_plan_data
from orchard.world import obstacles_mesh


@pytest.fixture(scope="module")
def tight_block(ur5: Robot) -> tuple[Any, dict[str, Any]]:
    """Trees 1 m apart as in the catalog blocks, two robots."""
    world = stick_block(tree_spacing_m=1.0)
    return world, plan_to_dict(plan_world(world, ur5, PlanParams(fleet=2)))


def work_intervals(plan: dict[str, Any]) -> list[tuple[float, float, int, np.ndarray]]:
    centres = {z["id"]: np.array(z["center"][:2]) for z in plan["zones"]}
    return [
        (s["start_s"] + s["move"]["time_s"], s["end_s"], r, centres[s["zone"]])
        for r, robot in enumerate(plan["robots"])
        for s in robot["route"]
    ]


def test_shoulders_keep_the_safety_distance_while_working(
    tight_block: tuple[Any, dict[str, Any]],
) -> None:
    _, plan = tight_block
    limit = max(r["safety_distance_m"] for r in plan["robots"])
    spans = work_intervals(plan)
    for a0, a1, ra, pa in spans:
        for b0, b1, rb, pb in spans:
            if ra < rb and a0 < b1 - 1e-9 and b0 < a1 - 1e-9:
                assert float(np.linalg.norm(pa - pb)) >= limit - 1e-9


def test_both_robots_work_and_the_plan_validates(tight_block: tuple[Any, dict[str, Any]]) -> None:
    world, plan = tight_block
    assert all(r["route"] for r in plan["robots"])
    units = [s["unit"] for r in plan["robots"] for s in r["route"]]
    runs = [u for k, u in enumerate(units) if k == 0 or units[k - 1] != u]
    assert len(runs) == len(set(runs)), "each tree side is worked in one go by one robot"
    assert validate_plan_data(plan, obstacles_mesh(world)) == []
