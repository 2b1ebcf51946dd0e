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


def test_setup_adds_zones_times_setup_to_a_one_robot_makespan(ur5: Robot) -> None:
    """The tree plans are the same whatever ``setup_s``; one robot works every zone in
    turn, so each second of setup per zone adds exactly one second per zone."""
    from dataclasses import replace

    from orchard.plan.fleet_stage import fleet_routes
    from orchard.plan.pipeline import plan_trees

    world = stick_block()
    params = PlanParams(fleet=1)
    trees = plan_trees(world, replace(ur5, setup_s=None), params)
    zones = sum(len(t.zones) for t in trees)
    assert zones > 1
    base, _ = fleet_routes(world, replace(ur5, setup_s=0.0), params, trees)
    slow, _ = fleet_routes(world, replace(ur5, setup_s=2.5), params, trees)
    unset, _ = fleet_routes(world, replace(ur5, setup_s=None), params, trees)
    assert slow[0].finish_s - base[0].finish_s == pytest.approx(zones * 2.5, abs=1e-9)
    assert unset[0].finish_s == base[0].finish_s  # missing setup_s counts as 0


def test_setup_is_recorded_and_checked_by_the_validator(ur5: Robot) -> None:
    from dataclasses import replace

    from orchard.validate.timing import check_timing

    world = stick_block()
    plan = plan_to_dict(plan_world(world, replace(ur5, setup_s=4.0), PlanParams(fleet=1)))
    assert all(r["setup_s"] == 4.0 for r in plan["robots"])
    assert check_timing(plan) == []
    step = plan["robots"][0]["route"][0]
    step["end_s"] -= 2.0  # shorter than move + setup + arm work
    assert any("needs" in f.message for f in check_timing(plan))


def test_a_one_sided_arm_turns_in_a_headland_between_the_rows_of_an_aisle(ur5: Robot) -> None:
    """With the arm on one side, a base that works row 0's north side and then row 1's
    south side (both from aisle 1) must face the other way: its drive between them
    goes out to a headland line; the plan validates, safety included."""
    from dataclasses import replace

    from orchard.fleet import AisleLayout
    from orchard.plan.fleet_stage import fleet_result
    from orchard.plan.pipeline import plan_trees

    world = stick_block()
    layout = AisleLayout.from_world(world)
    trees = plan_trees(world, ur5, PlanParams(fleet=1))
    for arm in ("left", "right"):
        result = fleet_result(world, replace(ur5, side=arm), PlanParams(fleet=1), trees)
        steps = result.routes[0].steps
        firsts = [k for k in range(1, len(steps)) if steps[k].unit != steps[k - 1].unit]
        turns = 0
        for k in firsts:
            before, after = steps[k - 1].unit, steps[k].unit
            same_aisle = abs(steps[k - 1].base_xy[1] - steps[k].base_xy[1]) < 1e-9
            if same_aisle and before.split(":")[1] != after.split(":")[1]:
                xs = steps[k].move.path[:, 0]
                assert xs.min() <= layout.west_x_m + 1e-9 or xs.max() >= layout.east_x_m - 1e-9
                turns += 1
        assert turns >= 1
    plan = plan_to_dict(plan_world(world, replace(ur5, side="left"), PlanParams(fleet=2)))
    assert validate_plan_data(plan, obstacles_mesh(world)) == []
