"""Robot catalog and robot-file validation."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from orchard.errors import InputError
from orchard.fleet import Robot, list_robots, load_robot
from orchard.fleet.robot import PLAUSIBLE_MAX
from orchard.fleet.robot_file import SCHEMA

ROBOTS_DIR = Path(__file__).resolve().parents[2] / "robots"
GOOD = (ROBOTS_DIR / "ur5-lift.toml").read_text(encoding="utf-8")


def test_catalog_lists_and_loads_every_robot() -> None:
    names = [name for name, _ in list_robots()]
    assert {"ur5-lift", "cartesian"} <= set(names)
    for name, description in list_robots():
        assert description and "\n" not in description
        robot = load_robot(name)
        assert isinstance(robot, Robot) and robot.name == name


def test_ur5_lift_figures() -> None:
    robot = load_robot("ur5-lift")
    assert robot.reach_m == 0.85 and robot.beta_m == pytest.approx(1.7)
    assert robot.arm_speed_m_s == 0.5
    assert 3.0 <= robot.pick_s <= 4.0
    assert (robot.lift_min_m, robot.lift_max_m) == (0.3, 3.5)
    cartesian = load_robot("cartesian")
    assert cartesian.reach_m == pytest.approx(0.6)
    assert cartesian.arm_speed_m_s > robot.arm_speed_m_s
    assert cartesian.pick_s < robot.pick_s


def test_load_by_path_and_name_default(tmp_path: Path) -> None:
    path = tmp_path / "my-bot.toml"
    path.write_text(GOOD.replace('name = "ur5-lift"\n', ""), encoding="utf-8")
    assert load_robot(path).name == "my-bot"
    assert load_robot(str(path)).reach_m == 0.85


def _replace_line(text: str, section: str, key: str, new_line: str | None) -> str:
    """Replace (or drop, when ``new_line`` is None) the line of ``key`` in ``section``."""
    out, current = [], ""
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            current = stripped.strip("[]")
        elif current == section and stripped.split("=")[0].strip() == key:
            if new_line is not None:
                out.append(new_line)
            continue
        out.append(line)
    return "\n".join(out) + "\n"


BAD_CASES = {
    "malformed": (GOOD.replace("reach_m = 0.85", "reach_m = = 0.85"), "TOML"),
    "unknown top key": (GOOD.replace("side =", 'colour = "red"\nside ='), "colour"),
    "unknown arm key": (
        GOOD.replace("reach_m = 0.85", "reach_m = 0.85\nreahc_m = 1"),
        "arm.reahc_m",
    ),
    "unknown section": (GOOD + "\n[wheels]\ncount = 4\n", "wheels"),
    "missing key": (_replace_line(GOOD, "arm", "pick_s", None), "arm.pick_s"),
    "missing section": (GOOD.split("[base]")[0], "[base]"),
    "missing description": (_replace_line(GOOD, "", "description", None), "description"),
    "negative": (_replace_line(GOOD, "arm", "reach_m", "reach_m = -1.0"), "arm.reach_m"),
    "zero": (
        _replace_line(GOOD, "base", "drive_speed_m_s", "drive_speed_m_s = 0"),
        "base.drive_speed_m_s",
    ),
    "nan": (_replace_line(GOOD, "shoulder", "speed_m_s", "speed_m_s = nan"), "shoulder.speed_m_s"),
    "inf": (_replace_line(GOOD, "arm", "pick_s", "pick_s = inf"), "arm.pick_s"),
    "text number": (_replace_line(GOOD, "arm", "speed_m_s", 'speed_m_s = "fast"'), "arm.speed_m_s"),
    "bool number": (_replace_line(GOOD, "base", "width_m", "width_m = true"), "base.width_m"),
    "lift order": (
        _replace_line(GOOD, "shoulder", "lift_min_m", "lift_min_m = 3.5"),
        "shoulder.lift_min_m",
    ),
    "bad side": (_replace_line(GOOD, "", "side", 'side = "up"'), "side"),
    "section not table": (
        GOOD.split("[arm]")[0] + "arm = 3\n[shoulder]" + GOOD.split("[shoulder]")[1],
        "arm must be a table",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_robot_file_names_file_and_key(tmp_path: Path, case: str) -> None:
    text, key = BAD_CASES[case]
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_robot(path)
    assert info.value.source == str(path)
    assert str(path) in str(info.value)
    assert key in info.value.problem


def test_bad_value_message_quotes_value(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(_replace_line(GOOD, "arm", "reach_m", "reach_m = -1.5"), encoding="utf-8")
    with pytest.raises(InputError, match=r"arm\.reach_m must be > 0, got -1\.5"):
        load_robot(path)


def test_a_value_in_another_unit_is_refused_as_implausible(tmp_path: Path) -> None:
    # a reach typed in millimetres (the UR5's 850 mm) is no harvesting robot's
    path = tmp_path / "mm.toml"
    path.write_text(_replace_line(GOOD, "arm", "reach_m", "reach_m = 850"), encoding="utf-8")
    with pytest.raises(InputError, match=r"arm\.reach_m must be at most 5 .* got 850"):
        load_robot(path)
    with pytest.raises(InputError, match="base_width_m must be at most 10"):
        Robot("r", base_width_m=12.0).validate()
    for robot_name, _ in list_robots():  # the catalog robots are far inside the limits
        robot = load_robot(robot_name)
        for name, limit in PLAUSIBLE_MAX.items():
            value = getattr(robot, name)
            assert value is None or value <= limit / 5, (robot_name, name)


def test_a_base_wider_than_the_aisles_is_refused(tmp_path: Path) -> None:
    from orchard.params import PlanParams
    from orchard.plan.tasks import tree_tasks
    from orchard.world import load_world

    wide = replace(load_robot("ur5-lift"), base_width_m=4.0)
    with pytest.raises(InputError, match=r"4 m wide, as wide as the 3.5 m between rows"):
        tree_tasks(load_world("demo"), wide, PlanParams())
    assert tree_tasks(load_world("paper-tree"), wide, PlanParams())  # a free tree: no rows


def test_missing_file_and_unknown_name() -> None:
    with pytest.raises(InputError, match="file not found"):
        load_robot("/nonexistent/robot.toml")
    with pytest.raises(InputError, match="no robot named"):
        load_robot("no-such-robot")


def test_schema_covers_every_robot_field() -> None:
    fields = set(Robot.__dataclass_fields__) - {"name"}
    assert set(SCHEMA.values()) == fields


def test_validate_on_dataclass() -> None:
    assert Robot("r").validate() == Robot("r")
    with pytest.raises(InputError, match="side must be one of"):
        Robot("r", side="top").validate()
    with pytest.raises(InputError, match="lift_min_m must be below lift_max_m"):
        Robot("r", lift_min_m=2.0, lift_max_m=1.0).validate()
    assert Robot("r", clearance_m=0.0, safety_distance_m=0.0).validate().clearance_m == 0.0


def test_arm_clearance_is_optional_with_a_default(tmp_path: Path) -> None:
    from orchard.fleet.robot import DEFAULT_ARM_CLEARANCE_M

    path = tmp_path / "old-bot.toml"
    path.write_text(_replace_line(GOOD, "arm", "clearance_m", None), encoding="utf-8")
    assert "clearance_m = 0.01" not in path.read_text(encoding="utf-8").split("[shoulder]")[0]
    assert load_robot(path).arm_clearance_m == DEFAULT_ARM_CLEARANCE_M
    path.write_text(_replace_line(GOOD, "arm", "clearance_m", "clearance_m = 0.035"), "utf-8")
    assert load_robot(path).arm_clearance_m == 0.035
    path.write_text(_replace_line(GOOD, "arm", "clearance_m", "clearance_m = -0.01"), "utf-8")
    with pytest.raises(InputError, match="arm.clearance_m"):
        load_robot(path)


def test_setup_is_optional_and_checked(tmp_path: Path) -> None:
    """An older robot file without setup_s stays valid: None, counted as 0 per zone."""
    assert load_robot("ur5-lift").setup_s is not None  # the catalog states its default
    lines = [line for line in GOOD.splitlines() if not line.replace(" ", "").startswith("setup_s=")]
    path = tmp_path / "old-bot.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    robot = load_robot(path)
    assert robot.setup_s is None and robot.zone_setup_s == 0.0
    path.write_text("setup_s = 2.5\n" + "\n".join(lines) + "\n", encoding="utf-8")
    assert load_robot(path).zone_setup_s == 2.5
    path.write_text("setup_s = -1.0\n" + "\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(InputError, match="setup_s must be >= 0"):
        load_robot(path)
