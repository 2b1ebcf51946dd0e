"""Holes of issue 10, each closed: the validator no longer trusts the plan's own figures,
accepts no NaN, never gives a traceback on a missing key, and sweeps the arm.

Each test fails on the validator before issue 10 (it passed the plan or raised)."""

from __future__ import annotations

import copy
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh
from mutate import move_apple, move_centre
from test_validate_cli import plan_folder
from validate_world import GoodPlan

from orchard.catalog import catalog_dir
from orchard.fleet.robot import Robot
from orchard.validate import Finding, check_plan, validate_plan, validate_plan_data
from orchard.validate.arm import ArmSummary, check_arm
from orchard.validate.queries import QueryBook, answer_measured, resolve
from orchard.validate.wood import survey_mesh

Plan = dict[str, Any]


def findings(good: GoodPlan, plan: Plan, **kw: Any) -> list[Finding]:
    return validate_plan_data(plan, good.mesh, **kw)


def kinds(found: list[Finding]) -> set[str]:
    return {f.kind for f in found}


@pytest.fixture
def plan(good: GoodPlan) -> Plan:
    return copy.deepcopy(good.data)


# --- the plan records the robot's figures ----------------------------------------------


def test_plan_records_the_robot_figures(good: GoodPlan, ur5: Robot) -> None:
    for robot in good.data["robots"]:
        assert robot["model"] == "ur5-lift"
        assert robot["reach_m"] == ur5.reach_m
        assert robot["arm_radius_m"] == ur5.arm_radius_m
        assert robot["arm_clearance_m"] == ur5.arm_clearance_m
        # where the planner's checked sweep (arm radius plus clearance) stops short of the
        # apple's surface: the stem allowance (0.05 m, surface to the tip) plus that radius
        swept = ur5.arm_radius_m + ur5.arm_clearance_m
        assert robot["stem_allowance_m"] == pytest.approx(0.05 + swept, abs=1e-9)
        assert robot["pick_s"] == ur5.pick_s and robot["arm_speed_m_s"] == ur5.arm_speed_m_s
    assert {a["radius_m"] for a in good.data["apples"]} == {0.04}


# --- robot figures against the robot file ----------------------------------------------


@pytest.mark.parametrize(
    "key", ["safety_distance_m", "lift_min_m", "lift_max_m", "base_length_m", "setup_s"]
)
def test_a_robot_figure_left_out_or_changed_is_a_finding(
    good: GoodPlan, plan: Plan, key: str
) -> None:
    # a figure the checks use, deleted or loosened, would switch its check off
    want = plan["robots"][0][key]
    del plan["robots"][0][key]
    found = [str(f) for f in findings(good, plan)]
    assert f"robot: r0: gives no {key} (the robot file says {float(want)})" in found
    plan["robots"][0][key] = want + 5.0
    found = [str(f) for f in findings(good, plan)]
    assert f"robot: r0: {key} {want + 5.0} but the robot file says {float(want)}" in found


@pytest.mark.parametrize("z", [-1.0, 6.0])
def test_a_move_under_the_ground_or_above_the_lift_is_a_finding(
    good: GoodPlan, plan: Plan, z: float
) -> None:
    step = next(s for s in plan["robots"][0]["route"] if len(s["move"]["path"]) > 2)
    step["move"]["path"][1][2] = z
    lift = [f for f in findings(good, plan) if f.kind == "lift"]
    assert len(lift) == 1 and "waypoint 1 is" in lift[0].message
    assert f"{z:.3f} m above the ground, outside the lift range" in lift[0].message


def test_unknown_robot_model_is_a_finding(good: GoodPlan, plan: Plan) -> None:
    plan["robots"][1]["model"] = "mystery-bot"
    found = findings(good, plan)
    assert [(f.kind, f.where) for f in found] == [("robot", "r1")]
    assert "unknown robot model 'mystery-bot'" in found[0].message


def test_halved_speeds_and_doubled_times_are_robot_findings(good: GoodPlan, plan: Plan) -> None:
    for robot in plan["robots"]:
        for key in ("shoulder_speed_m_s", "drive_speed_m_s", "arm_speed_m_s"):
            robot[key] /= 2.0
        robot["pick_s"] *= 2.0
        for step in robot["route"]:
            step["start_s"] *= 2.0
            step["end_s"] *= 2.0
            step["move"]["time_s"] *= 2.0
        robot["finish_s"] *= 2.0
    plan["metrics"]["makespan_s"] *= 2.0
    found = findings(good, plan)
    assert kinds(found) == {"robot"}
    assert {f.message.split()[0] for f in found} == {
        "shoulder_speed_m_s",
        "drive_speed_m_s",
        "arm_speed_m_s",
        "pick_s",
    }


def test_raised_beta_and_reach_hide_no_centre_moved_3_m(good: GoodPlan, plan: Plan) -> None:
    plan["beta_m"] = 1e9
    for robot in plan["robots"]:
        robot["reach_m"] = 1e9
    step = plan["robots"][0]["route"][-1]
    zone = next(z for z in plan["zones"] if z["id"] == step["zone"])
    move_centre(plan, zone["id"], np.asarray(zone["center"]) + [0.0, 0.0, 3.0])
    found = findings(good, plan)
    assert {("robot", "r0"), ("robot", "r1")} <= {(f.kind, f.where) for f in found}
    robot = [f for f in found if f.kind == "robot"]
    assert all("reach_m 1000000000.0 but the robot file says 0.85" in f.message for f in robot)
    # anything else is a consequence of the moved centre itself (its arm approaches, and
    # a shoulder 3 m higher than the lift reaches)
    assert {f.kind for f in found} <= {"robot", "arm", "collision", "lift"}


def test_raised_beta_alone_is_a_reach_finding(good: GoodPlan, plan: Plan) -> None:
    plan["beta_m"] = 1e9
    step = plan["robots"][0]["route"][-1]
    zone = next(z for z in plan["zones"] if z["id"] == step["zone"])
    move_centre(plan, zone["id"], np.asarray(zone["center"]) + [0.0, 0.0, 3.0])
    found = findings(good, plan)
    assert "reach" in kinds(found)
    assert {f.where for f in found if f.kind == "reach"} >= {"r0", "r1", *step["picks"]}


def test_robot_file_option(good: GoodPlan, plan: Plan, tmp_path: Path) -> None:
    same = tmp_path / "mine.toml"
    shutil.copy(catalog_dir("robots") / "ur5-lift.toml", same)
    assert validate_plan(good.folder, robot_file=same) == []
    other = findings(good, plan, robot_file=catalog_dir("robots") / "cartesian.toml")
    assert kinds(other) == {"robot"}
    assert {"r0", "r1"} == {f.where for f in other}
    assert any(f.message == "model 'ur5-lift' but the robot file is 'cartesian'" for f in other)
    assert any(f.message.startswith("reach_m 0.85 but the robot file says 0.6") for f in other)


def test_robot_file_option_on_the_command_line(
    good: GoodPlan, cli: Callable[..., Any], tmp_path: Path
) -> None:
    run = cli("validate", str(good.folder), "--robot", "ur5-lift")
    assert run.code == 0
    run = cli("validate", str(good.folder), "--robot", "cartesian")
    assert run.code == 1 and all(line.startswith("robot: r") for line in run.out_lines)
    run = cli("validate", str(good.folder), "--robot", str(tmp_path / "none.toml"))
    assert run.code == 2 and run.out == "" and len(run.err_lines) == 1
    assert "none.toml" in run.err and "Traceback" not in run.err


def test_custom_model_validates_with_its_robot_file(
    good: GoodPlan, plan: Plan, tmp_path: Path
) -> None:
    text = (
        (catalog_dir("robots") / "ur5-lift.toml")
        .read_text()
        .replace('name = "ur5-lift"', 'name = "my-arm"')
    )
    (tmp_path / "my-arm.toml").write_text(text)
    for robot in plan["robots"]:
        robot["model"] = "my-arm"
    assert kinds(findings(good, plan)) == {"robot"}  # not in the catalog
    assert findings(good, plan, robot_file=tmp_path / "my-arm.toml") == []


def test_long_stem_allowance_and_huge_apples_are_findings(good: GoodPlan, plan: Plan) -> None:
    plan["robots"][0]["stem_allowance_m"] = 5.0  # would leave every approach unchecked
    plan["apples"][0]["radius_m"] = 2.0
    found = findings(good, plan)
    assert {(f.kind, f.where) for f in found} == {("robot", "r0"), ("apple", "t0-a0")}


# --- finite numbers, keys and types ----------------------------------------------------

NAN_PLACES = [
    ("zones", 0, "center", 1),
    ("robots", 0, "route", 0, "move", "length_m"),
    ("robots", 1, "route", 1, "start_s"),
    ("apples", 3, "xyz", 2),
    ("beta_m",),
    ("robots", 1, "route", 0, "move", "path", 0, 1),
    ("robots", 0, "reach_m"),
    ("metrics", "makespan_s"),
    ("metrics", "efficiency"),
]


def where_of(place: tuple[Any, ...]) -> str:
    text = ""
    for key in place:
        text += f"[{key}]" if isinstance(key, int) else (f".{key}" if text else key)
    return text


def put(plan: Plan, place: tuple[Any, ...], value: Any) -> None:
    node: Any = plan
    for key in place[:-1]:
        node = node[key]
    node[place[-1]] = value


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
@pytest.mark.parametrize("place", NAN_PLACES, ids=where_of)
def test_non_finite_numbers_are_findings(
    good: GoodPlan, plan: Plan, place: tuple[Any, ...], value: float
) -> None:
    put(plan, place, value)
    found = findings(good, plan)
    assert [(f.kind, f.where) for f in found] == [("number", where_of(place))]


MISSING = [
    ("robots", 0, "route", 1, "move", "path"),
    ("robots", 1, "route"),
    ("robots", 0, "route", 0, "picks"),
    ("robots", 0, "route", 0, "start_s"),
    ("robots", 0, "reach_m"),
    ("robots", 1, "arm_radius_m"),
    ("robots", 0, "stem_allowance_m"),
    ("robots", 0, "model"),
    ("zones", 2, "center"),
    ("apples", 0, "xyz"),
    ("metrics",),
    ("unreachable",),
]


@pytest.mark.parametrize("place", MISSING, ids=where_of)
def test_missing_keys_are_findings(
    good: GoodPlan, plan: Plan, place: tuple[Any, ...], cli: Callable[..., Any], tmp_path: Path
) -> None:
    node: Any = plan
    for key in place[:-1]:
        node = node[key]
    del node[place[-1]]
    found = findings(good, plan)
    assert [(f.kind, f.where, f.message) for f in found] == [
        ("format", where_of(place[:-1]) or "plan", f"has no {place[-1]!r}")
    ]
    run = cli("validate", str(plan_folder(good, tmp_path / "p", plan)))
    assert run.code == 1 and "Traceback" not in run.err
    assert run.out_lines == [str(f) for f in found]


@pytest.mark.parametrize(
    "place, value",
    [
        (("robots", 0, "route"), "nowhere"),
        (("robots", 0, "route", 0, "picks"), 3),
        (("robots", 0, "route", 0, "move", "path"), [[1.0, 2.0]]),
        (("robots", 0, "route", 0, "move", "path"), []),
        (("robots", 0, "route", 0, "move"), None),
        (("zones", 0, "apples"), [1, 2]),
        (("apples", 0, "xyz"), "1,2,3"),
        (("robots", 0, "route", 0, "end_s"), "12"),
        (("robots",), {}),
        (("world",), []),
    ],
    ids=lambda v: where_of(v) if isinstance(v, tuple) else repr(v)[:12],
)
def test_wrong_types_are_findings(
    good: GoodPlan, plan: Plan, place: tuple[Any, ...], value: Any
) -> None:
    put(plan, place, value)
    found = findings(good, plan)
    assert found and kinds(found) == {"format"}
    assert all(f.where.startswith(where_of(place)) for f in found)


@pytest.mark.parametrize(
    "value, kind, message",
    [
        (True, "format", "must be a number, got True"),
        ("2.0", "format", "must be a number, got '2.0'"),
        (2e9, "number", "must be within +-1e+09, got 2000000000.0"),
    ],
)
@pytest.mark.parametrize(
    "place", [("zones", 1, "center", 2), ("robots", 0, "route", 0, "move", "path", 0, 0)],
    ids=where_of,
)  # fmt: skip
def test_a_bad_coordinate_among_good_points_is_named(
    good: GoodPlan, plan: Plan, place: tuple[Any, ...], value: Any, kind: str, message: str
) -> None:
    # points are checked a whole point at a time; a bad coordinate still gets its own path
    put(plan, place, value)
    found = [f for f in findings(good, plan) if f.kind in ("format", "number")]
    assert [(f.kind, f.where, f.message) for f in found] == [(kind, where_of(place), message)]


def test_a_plan_that_is_a_list_is_a_finding(good: GoodPlan) -> None:
    assert [(f.kind, f.where) for f in findings(good, [])] == [("format", "plan")]  # type: ignore[arg-type]


# --- the arm's approach ----------------------------------------------------------------


def test_picking_through_the_trunk_is_an_arm_finding(good: GoodPlan, plan: Plan) -> None:
    """An apple put just behind the trunk, seen from its zone's centre: the arm goes
    through the trunk (every other rule still holds)."""
    xyz = {a["id"]: np.asarray(a["xyz"]) for a in plan["apples"]}
    bases = {t["id"]: np.asarray(t["base"]) for t in plan["world"]["tree_list"]}
    for robot in plan["robots"]:
        for step in robot["route"]:
            zone = next(z for z in plan["zones"] if z["id"] == step["zone"])
            centre = np.asarray(zone["center"])
            axis = bases[zone["tree"]] + [0.0, 0.0, centre[2]]  # trunk axis at shoulder height
            gap = float(np.linalg.norm(axis - centre))
            if step["picks"] and 0.2 < gap < 0.6 and 0.3 < centre[2] < 2.5:
                apple = step["picks"][0]
                behind = axis + (axis - centre) / gap * 0.12
                assert np.linalg.norm(behind - centre) < plan["beta_m"] / 2
                break
        else:
            continue
        break
    else:
        pytest.fail("no zone centre near a trunk in the good plan")
    assert findings(good, plan) == []
    move_apple(plan, apple, behind)
    assert np.linalg.norm(xyz[apple] - behind) > 0.0
    found = findings(good, plan)
    assert [(f.kind, f.where) for f in found] == [("arm", apple)]
    assert "goes through wood" in found[0].message


def test_good_plan_reports_its_arm_clearance(good: GoodPlan) -> None:
    report = check_plan(good.data, good.mesh)
    assert report.findings == []
    assert report.arm is not None
    n_picks = sum(len(s["picks"]) for r in good.data["robots"] for s in r["route"])
    assert report.arm.approaches == n_picks
    assert report.arm.min_clearance_m >= report.arm.required_clearance_m > 0.0
    assert str(report.arm).startswith(f"arm: {n_picks} approaches swept, smallest clearance")


def _one_approach(wall_y: float, *, arm_r: float = 0.045, clearance_m: float | None = None) -> Plan:
    """A shoulder at the origin picking an apple 0.8 m along +x; a slab beside the path."""
    robot: dict[str, object] = {}
    if clearance_m is not None:
        robot["arm_clearance_m"] = clearance_m
    return {
        "apples": [{"id": "a", "xyz": [0.8, 0.0, 0.0], "radius_m": 0.04}],
        "zones": [{"id": "z", "center": [0.0, 0.0, 0.0]}],
        "robots": [
            {
                "id": "r0",
                "arm_radius_m": arm_r,
                "stem_allowance_m": 0.095,
                "route": [{"zone": "z", "picks": ["a"]}],
                **robot,
            }
        ],
    }


def arm_check(plan: Plan, mesh: trimesh.Trimesh) -> tuple[list[Finding], ArmSummary]:
    """The arm rule alone: its questions answered against ``mesh``."""
    book = QueryBook()
    pending, questions = check_arm(plan, book)
    wood = survey_mesh(mesh.vertices, mesh.faces)
    answers = answer_measured(book.queries(), wood, needed=questions.indices)
    return resolve(pending, answers), questions.summary(answers.distances)


def slab(y_near: float) -> trimesh.Trimesh:
    """A box from x 0.2..0.5 whose face nearest the arm's path is at y = y_near."""
    box = trimesh.creation.box(extents=[0.3, 0.2, 0.2])
    box.apply_translation([0.35, y_near + 0.1, 0.0])
    return box


@pytest.mark.parametrize(
    "y_near, clearance_m, expect",
    [
        (0.057, 0.01, "clear"),  # 12 mm clear of the arm: more than its 10 mm clearance
        (0.050, 0.01, "closer than the robot's arm clearance"),  # 5 mm: not enough
        (0.050, None, "clear"),  # an older plan without the field: no contact is enough
        (0.043, 0.01, "into wood"),  # 2 mm inside the slab
        (-0.05, 0.01, "through wood"),  # the path goes through the slab
    ],
)
def test_an_approach_within_the_arm_clearance_is_rejected(
    y_near: float, clearance_m: float | None, expect: str
) -> None:
    plan = _one_approach(y_near, clearance_m=clearance_m)
    found, summary = arm_check(plan, slab(y_near))
    assert summary.approaches == 1
    # a path through the wood has distance 0 to it: clearance minus the arm radius
    assert summary.min_clearance_m == pytest.approx(max(y_near, 0.0) - 0.045, abs=1e-6)
    assert summary.required_clearance_m == (clearance_m or 0.0)
    if expect == "clear":
        assert found == []
    else:
        assert [f.kind for f in found] == ["arm"] and expect in found[0].message


def test_arm_sweep_stops_the_recorded_allowance_short() -> None:
    """A wall just beyond where the sweep stops is not touched; just before it, it is."""
    plan = _one_approach(0.0)
    stop = 0.8 - 0.04 - 0.095  # the apple's centre minus radius_m and stem_allowance_m
    for x_wall, hit in ((stop + 0.045 + 0.002, False), (stop + 0.045 - 0.02, True)):
        wall = trimesh.creation.box(extents=[0.01, 0.4, 0.4])
        wall.apply_translation([x_wall + 0.005, 0.0, 0.0])
        found, _ = arm_check(plan, wall)
        assert bool(found) == hit, x_wall
