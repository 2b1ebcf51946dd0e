"""The ``lane`` rule: no robot's base drives through or into another's in an aisle.

Hand-solved: one row (y = 0) from x = 0 to 10, aisles at y = -1.75 and 1.75, robots at
1 m/s (base) and 0.5 m/s (shoulder), shoulders on the aisle line (no way out or in).
A works at x = 5 in the south aisle from 7 s to 107 s; B drives from the west headland
line (x = -2) to x = 8 in the same aisle."""

from __future__ import annotations

from typing import Any

import numpy as np
from validate_world import GoodPlan

from orchard.validate import validate_plan_data
from orchard.validate.aisles import check_lanes

Y = -1.75


def _robot(
    rid: str, unit: str, x_m: float, start_s: float, work_s: float, climb_m: float = 0.0
) -> dict[str, Any]:
    drive = float(np.hypot(x_m + 2.0, climb_m))
    return {
        "id": rid,
        "depot": [-2.0, Y, 1.2],
        "drive_speed_m_s": 1.0,
        "shoulder_speed_m_s": 0.5,
        "safety_distance_m": 2.0,
        "route": [
            {
                "zone": f"{unit}-z0",
                "unit": unit,
                "base": [x_m, Y],
                "move": {
                    "path": [[-2.0, Y, 1.2], [x_m, Y, 1.2 + climb_m]],
                    "time_s": drive,
                    "drive_m": drive,
                    "shoulder_m": 0.0,
                },
                "start_s": start_s,
                "end_s": start_s + drive + work_s,
            }
        ],
    }


def _plan(b_start_s: float, b_climb_m: float = 0.0) -> dict[str, Any]:
    return {
        "world": {
            "rows": [{"y_m": 0.0, "x_start_m": 0.0, "x_end_m": 10.0}],
            "row_spacing_m": 3.5,
        },
        "robots": [_robot("A", "ta:south", 5.0, 0.0, 100.0),
                   _robot("B", "tb:south", 8.0, b_start_s, 10.0, b_climb_m)],
    }  # fmt: skip


def test_a_drive_through_a_working_robot_is_a_lane_finding() -> None:
    # both leave the depot at 0 s along the same line: one finding per pair of steps
    found = check_lanes(_plan(0.0))
    assert [(f.kind, f.where) for f in found] == [("lane", "A step 0 (ta:south-z0)")]
    assert "driving 0.00 m from B step 0 (tb:south-z0) (driving)" in found[0].message
    # B leaving once A stands at x = 5 (from 7 s) drives through it
    late = check_lanes(_plan(20.0))
    assert [(f.kind, f.where) for f in late] == [("lane", "A step 0 (ta:south-z0)")]
    assert "standing 0.00 m from B step 0 (tb:south-z0) (driving)" in late[0].message


def test_entering_the_rows_once_the_other_has_left_is_clean() -> None:
    # B reaches the rows' west end (x = 0) 2 m after leaving, at A's end of work (107 s)
    assert check_lanes(_plan(105.0)) == []
    assert len(check_lanes(_plan(104.5))) == 1  # half a second early: it meets A there


def test_over_sloped_ground_a_drive_may_run_late_by_its_climb() -> None:
    # B's drive climbs 1 m over its 10 m: 10.0499 m, 0.0499 s longer than in plan view,
    # where the fleet's schedule measures it; 0.02 s early is within that, 0.1 s is not
    assert check_lanes(_plan(104.98, b_climb_m=1.0)) == []
    assert len(check_lanes(_plan(104.9, b_climb_m=1.0))) == 1
    assert len(check_lanes(_plan(104.98))) == 1  # on flat ground the rule is exact


def test_a_robot_without_bases_is_not_checked() -> None:
    plan = _plan(0.0)
    del plan["robots"][1]["route"][0]["base"]
    assert check_lanes(plan) == []


def test_the_headland_is_not_checked() -> None:
    plan = _plan(0.0)
    plan["world"]["rows"][0]["x_start_m"] = 9.0  # both robots' spots in the headland now
    plan["world"]["rows"][0]["x_end_m"] = 10.0
    assert check_lanes(plan) == []


def test_the_planners_two_robot_plan_has_no_lane_finding(good: GoodPlan) -> None:
    assert len(good.data["robots"]) == 2
    assert [f for f in validate_plan_data(good.data, good.mesh) if f.kind == "lane"] == []
