"""The validator's platform rules: each zone's shoulder height above the plan's ground
lies in its robot's lift range, and in a world of rows the shoulder stays within half
the base's length of its base along the rows."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
from validate_world import GoodPlan

from orchard.validate import validate_plan_data


@pytest.fixture
def plan(good: GoodPlan) -> dict[str, Any]:
    return copy.deepcopy(good.data)


def _lifted_ground(plan: dict[str, Any], dz: float) -> None:
    """A level ground ``dz`` above z = 0 under the whole plan."""
    xy = np.array([z["center"][:2] for z in plan["zones"]])
    lo, hi = xy.min(axis=0) - 10.0, xy.max(axis=0) + 10.0
    corners = [[lo[0], lo[1], dz], [hi[0], lo[1], dz], [hi[0], hi[1], dz], [lo[0], hi[1], dz]]
    plan["world"]["ground"] = {"source": "file", "points_xyz": corners}


def test_zones_below_the_lift_over_a_higher_ground_are_lift_findings(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    _lifted_ground(plan, 1.0)
    found = validate_plan_data(plan, good.mesh)
    assert {f.kind for f in found} == {"lift"}
    low = {z["id"] for z in plan["zones"] if z["center"][2] - 1.0 < plan["robots"][0]["lift_min_m"]}
    assert low and {f.where for f in found if " step " not in f.where} == low
    # the moves' waypoints too: the aisle legs at carry height are now under the lift
    assert any(" step " in f.where and "waypoint" in f.message for f in found)


def test_a_zone_raised_above_the_lift_is_a_lift_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    zone = plan["zones"][0]
    _lifted_ground(plan, zone["center"][2] - plan["robots"][0]["lift_max_m"] - 0.01)
    found = [f for f in validate_plan_data(plan, good.mesh) if f.kind == "lift"]
    assert zone["id"] in {f.where for f in found}
    assert "above the ground" in found[0].message


def test_plans_without_a_lift_range_are_not_checked(good: GoodPlan, plan: dict[str, Any]) -> None:
    _lifted_ground(plan, 1.0)
    for robot in plan["robots"]:
        del robot["lift_min_m"], robot["lift_max_m"]
    assert [f for f in validate_plan_data(plan, good.mesh) if f.kind == "lift"] == []


def test_a_shoulder_far_along_the_row_from_its_base_is_a_base_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    step = plan["robots"][0]["route"][0]
    step["base"] = [step["base"][0] + 2.0, step["base"][1]]
    found = [f for f in validate_plan_data(plan, good.mesh) if f.kind == "base"]
    assert [f.where for f in found] == [f"r0 step 0 ({step['zone']})"]
    assert "more than half the base's length (0.9 m)" in found[0].message


def test_a_base_standing_off_its_aisle_is_a_base_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    """Moved across the row, into the row itself (found by fuzzing: only the offset
    along the rows was checked)."""
    step = plan["robots"][0]["route"][0]
    step["base"] = [step["base"][0], step["base"][1] + 1.2]
    found = [f for f in validate_plan_data(plan, good.mesh) if f.kind == "base"]
    assert any("from the nearest aisle's centre line" in f.message for f in found)


def test_a_base_in_the_aisle_across_its_tree_is_a_base_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    """Moved to the aisle on the other side of its tree's row (found by tamper testing:
    the base stood on an aisle's line and near enough along the row, so it passed)."""
    rows = sorted(float(r["y_m"]) for r in plan["world"]["rows"])
    spacing = float(plan["world"]["row_spacing_m"])
    centres = {z["id"]: z["center"] for z in plan["zones"]}
    step = next(s for s in plan["robots"][0]["route"] if abs(centres[s["zone"]][1]) > 0.2)
    y = float(step["base"][1])
    row = min(rows, key=lambda r: abs(r - y))
    step["base"] = [step["base"][0], 2 * row - y]  # the same distance, across the row
    assert abs(abs(step["base"][1] - row) - spacing / 2) < 1e-6
    found = [f for f in validate_plan_data(plan, good.mesh) if f.kind == "base"]
    assert any("past a row's line (or its tree's plane)" in f.message for f in found)
