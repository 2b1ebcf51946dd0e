"""The validator accepts the good plan and rejects each broken rule with the right kind.

Each test changes one thing in a copy of the good plan, keeping the other rules
intact where the change allows it (see ``mutate``), and checks the findings.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
from mutate import delay, move_centre, polyline_m, set_path
from validate_world import ROW_SPACING_M, TREE_SPACING_M, GoodPlan

from orchard.validate import Finding, validate_plan, validate_plan_data


def findings(good: GoodPlan, plan: dict[str, Any]) -> list[Finding]:
    return validate_plan_data(plan, good.mesh)


def kinds(found: list[Finding]) -> set[str]:
    return {f.kind for f in found}


@pytest.fixture
def plan(good: GoodPlan) -> dict[str, Any]:
    return copy.deepcopy(good.data)


def step_index(plan: dict[str, Any], robot: int, *, min_picks: int = 1) -> int:
    """The first step of ``robot`` with at least ``min_picks`` picks."""
    route = plan["robots"][robot]["route"]
    return next(i for i, s in enumerate(route) if len(s["picks"]) >= min_picks)


def test_good_plan_is_clean(good: GoodPlan) -> None:
    assert validate_plan(good.folder) == []
    assert len(good.data["robots"]) == 2
    assert all(r["route"] for r in good.data["robots"]), "both robots work"
    assert len({z["tree"] for z in good.data["zones"]}) == len(good.world.trees)


def test_dropped_apple_is_a_coverage_finding(good: GoodPlan, plan: dict[str, Any]) -> None:
    step = plan["robots"][0]["route"][step_index(plan, 0)]
    apple = step["picks"].pop(0)
    found = findings(good, plan)
    assert kinds(found) == {"coverage"}
    assert [f.where for f in found] == [apple]


def test_apple_picked_twice_is_a_coverage_finding(good: GoodPlan, plan: dict[str, Any]) -> None:
    step = plan["robots"][1]["route"][step_index(plan, 1, min_picks=2)]
    twice, lost = step["picks"][0], step["picks"][1]
    step["picks"][1] = twice  # the arm path only gets shorter: timing still holds
    found = findings(good, plan)
    assert kinds(found) == {"coverage"}
    assert sorted(f.where for f in found) == sorted([twice, lost])
    assert any("2 times" in f.message for f in found if f.where == twice)


def test_waypoint_in_a_branch_is_a_collision(good: GoodPlan, plan: dict[str, Any]) -> None:
    r, i = 0, 1
    step = plan["robots"][r]["route"][i]
    tree = good.world.tree(step["zone"].split("-")[0])
    inside = (tree.branch_p0[1] + tree.branch_p1[1]) / 2.0  # on a side branch's axis
    path = step["move"]["path"]
    set_path(plan, r, i, [path[0], inside.tolist(), *path[1:]], drive=False)
    found = findings(good, plan)
    assert kinds(found) == {"collision"}
    assert any(f.where.startswith(f"r{r} step {i} ") for f in found)
    assert any(f.where == "waypoint" and "inside wood" in f.message for f in found)


def test_centre_out_of_reach_is_a_reach_finding(good: GoodPlan, plan: dict[str, Any]) -> None:
    step = plan["robots"][0]["route"][-1]  # the last step: only its own times change
    zone = next(z for z in plan["zones"] if z["id"] == step["zone"])
    xyz = {a["id"]: np.array(a["xyz"]) for a in plan["apples"]}
    centre = np.array(zone["center"])
    far = max(zone["apples"], key=lambda a: float(np.linalg.norm(xyz[a] - centre)))
    away = (centre - xyz[far]) / np.linalg.norm(centre - xyz[far])
    gap = plan["beta_m"] / 2.0 - float(np.linalg.norm(xyz[far] - centre))
    move_centre(plan, zone["id"], centre + (gap + 0.01) * away)
    found = findings(good, plan)
    assert kinds(found) == {"reach"}
    assert far in {f.where for f in found}


def test_step_shorter_than_its_work_is_a_timing_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    step = plan["robots"][0]["route"][1]
    step["end_s"] -= 1.0
    found = findings(good, plan)
    assert kinds(found) == {"timing"}
    assert [f.where for f in found] == [f"r0 step 1 ({step['zone']})"]
    assert "needs" in found[0].message


def test_move_not_from_previous_position_is_a_move_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    r, i = 1, 2
    path = copy.deepcopy(plan["robots"][r]["route"][i]["move"]["path"])
    path[0][2] += 0.02
    set_path(plan, r, i, path, drive=False)
    found = findings(good, plan)
    assert kinds(found) == {"move"}
    zone = plan["robots"][r]["route"][i]["zone"]
    assert [(f.where, f.message) for f in found] == [
        (f"r{r} step {i} ({zone})", "does not start at the shoulder position")
    ]


def test_two_robots_on_one_tree_at_once_is_a_safety_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    copied = copy.deepcopy(plan["robots"][0]["route"][2])
    route = plan["robots"][1]["route"]
    at = next((k for k, s in enumerate(route) if s["start_s"] > copied["start_s"]), len(route))
    route.insert(at, copied)
    found = findings(good, plan)
    assert "safety" in kinds(found)
    safety = [f for f in found if f.kind == "safety"]
    assert any(
        {f.where.split(" (")[0], f.message.split(" from ")[1].split(" (")[0]}
        == {"r0 step 2", f"r1 step {at}"}
        for f in safety
    ), safety


def _row_of(plan: dict[str, Any], xyz: list[float]) -> int:
    """Index of the row nearest to a point (the row a shoulder position works)."""
    rows = plan["world"]["rows"]
    return min(range(len(rows)), key=lambda k: abs(rows[k]["y_m"] - xyz[1]))


def _foreign_x(plan: dict[str, Any], row: int, allowed_x: list[float]) -> float:
    """An x in the cell of a tree of ``row`` that the step does not work, 0.6 m from its
    trunk (under its crown, clear of its wood at 0.5 m height)."""
    y = plan["world"]["rows"][row]["y_m"]
    bases = [t["base"][0] for t in plan["world"]["tree_list"] if abs(t["base"][1] - y) < 1e-6]
    far = max(sorted(bases), key=lambda bx: min(abs(bx - a) for a in allowed_x))
    return float(far) + 0.6


def _out_to_aisle(start: list[float], row_y: float, side: float, x: float) -> list[list[float]]:
    """Waypoints from a shoulder position out to the middle of its aisle at its own
    height, down to 0.5 m and along the aisle to ``x``: clear of every crown."""
    y = row_y + 0.5 * ROW_SPACING_M * side
    return [[start[0], y, start[2]], [start[0], y, 0.5], [x, y, 0.5]]


def test_segment_across_a_row_between_trees_is_a_row_finding(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    r, i = 1, len(plan["robots"][1]["route"]) - 1  # the last step: only its times change
    step = plan["robots"][r]["route"][i]
    k = _row_of(plan, step["move"]["path"][0])
    row = plan["world"]["rows"][k]
    trees = {t["id"]: t["base"] for t in plan["world"]["tree_list"]}
    previous = plan["robots"][r]["route"][i - 1]["zone"].split("-")[0]
    allowed_x = [trees[t][0] for t in (previous, step["zone"].split("-")[0])]
    x = _foreign_x(plan, k, allowed_x)
    assert all(abs(x - bx) > TREE_SPACING_M / 2 for bx in allowed_x)
    path = step["move"]["path"]
    side = float(np.sign(path[0][1] - row["y_m"]))
    assert side == np.sign(path[1][1] - row["y_m"]) != 0  # the excursion starts and ends there
    near, far = [x, row["y_m"] + 0.5 * side, 0.5], [x, row["y_m"] - 0.5 * side, 0.5]
    out = _out_to_aisle(path[0], row["y_m"], side, x)
    set_path(plan, r, i, [path[0], *out, near, far, near, *out[::-1], *path[1:]], drive=True)
    assert polyline_m(plan["robots"][r]["route"][i]["move"]["path"]) > polyline_m(path)
    found = findings(good, plan)
    assert kinds(found) == {"row"}
    assert len(found) == 2  # across and back
    assert all(f.where == f"r{r} step {i} ({step['zone']})" for f in found)
    assert all(f"crosses row {k} at x={x:.3f} m" in f.message for f in found)


def test_wrong_makespan_is_a_metrics_finding(good: GoodPlan, plan: dict[str, Any]) -> None:
    plan["metrics"]["makespan_s"] += 10.0
    found = findings(good, plan)
    assert kinds(found) == {"metrics"}
    assert [f.where for f in found] == ["makespan_s"]


def test_consistent_delay_is_still_clean(good: GoodPlan, plan: dict[str, Any]) -> None:
    """The edit helpers themselves keep a plan valid (so the findings above are the edits')."""
    delay(plan, 0, len(plan["robots"][0]["route"]) - 1, 5.0)
    assert findings(good, plan) == []


def test_row_crossing_through_a_waypoint_on_the_row_line(
    good: GoodPlan, plan: dict[str, Any]
) -> None:
    r, i = 1, len(plan["robots"][1]["route"]) - 1
    step = plan["robots"][r]["route"][i]
    path = step["move"]["path"]
    trees = {t["id"]: t["base"] for t in plan["world"]["tree_list"]}
    previous = plan["robots"][r]["route"][i - 1]["zone"].split("-")[0]
    k = _row_of(plan, path[0])
    x = _foreign_x(plan, k, [trees[t][0] for t in (previous, step["zone"].split("-")[0])])
    y = plan["world"]["rows"][k]["y_m"]
    side = float(np.sign(path[0][1] - y))
    near, on, far = [x, y + 0.5 * side, 0.5], [x, y, 0.5], [x, y - 0.5 * side, 0.5]
    out = _out_to_aisle(path[0], y, side, x)
    set_path(plan, r, i, [path[0], *out, near, on, far, on, near, *out[::-1], *path[1:]],
             drive=True)  # fmt: skip
    assert kinds(findings(good, plan)) == {"row"}


def _one_tree_rows(crossing_tree: str) -> dict:  # type: ignore[type-arg]
    """Two rows of one tree each (hedges given whole, no tree spacing); a move of a zone
    of ``crossing_tree`` crosses row 0's line halfway along it."""
    return {
        "world": {
            "rows": [
                {"index": 0, "y_m": 0.0, "x_start_m": 0.0, "x_end_m": 10.0},
                {"index": 1, "y_m": 3.5, "x_start_m": 0.0, "x_end_m": 10.0},
            ],
            "row_spacing_m": 3.5,
            "tree_spacing_m": 0.0,
            "tree_list": [
                {"id": "h0", "base": [5.0, 0.02, 0.0]},
                {"id": "h1", "base": [5.0, 3.5, 0.0]},
            ],
        },
        "zones": [{"id": "z", "tree": crossing_tree}],
        "robots": [
            {
                "id": "r0",
                "route": [{"zone": "z", "move": {"path": [[2.0, -0.1, 1.0], [2.5, 0.1, 1.0]]}}],
            }
        ],
    }


def test_a_row_of_one_tree_is_that_trees_cell() -> None:
    """A hedge given whole owns its row: its own moves may cross the line (a shoulder
    reaches just past it), another row's tree's may not."""
    from orchard.validate.moves import check_rows

    assert check_rows(_one_tree_rows("h0")) == []
    (finding,) = check_rows(_one_tree_rows("h1"))
    assert finding.kind == "row" and "crosses row 0" in finding.message


def _turned(plan: dict, degrees: float, origin: tuple[float, float]) -> dict:  # type: ignore[type-arg]
    """``plan`` (rows along x) as a plan of the same rows turned by ``degrees`` about
    ``origin``: its rows stay in that frame, its points are turned into the world."""
    a = np.radians(degrees)
    turn = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])

    def world(p: list[float]) -> list[float]:
        xy = np.asarray(origin) + turn @ np.asarray(p[:2])
        return [float(xy[0]), float(xy[1]), *p[2:]]

    out = copy.deepcopy(plan)
    out["world"]["row_frame"] = {"heading_deg": degrees, "origin_xy": list(origin)}
    for t in out["world"]["tree_list"]:
        t["base"] = world(t["base"])
    for robot in out["robots"]:
        for step in robot["route"]:
            step["move"]["path"] = [world(p) for p in step["move"]["path"]]
    return out


def test_rows_given_in_a_row_frame_are_checked_there() -> None:
    """The same rows and moves turned 120 degrees about a far point: the same findings;
    unturned, the turned plan's moves cross nothing of the rows as if they ran along x."""
    from orchard.validate.moves import check_rows

    own, other = _one_tree_rows("h0"), _one_tree_rows("h1")
    assert check_rows(_turned(own, 120.0, (640_000.0, 5_100_000.0))) == []
    (finding,) = check_rows(_turned(other, 120.0, (640_000.0, 5_100_000.0)))
    assert finding.kind == "row" and finding.message == "crosses row 0 at x=2.250 m"
    unframed = _turned(other, 120.0, (640_000.0, 5_100_000.0))
    del unframed["world"]["row_frame"]
    assert check_rows(unframed) == []  # read along x, the far points cross no row
