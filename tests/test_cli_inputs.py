"""Inputs are checked before planning starts: one line naming the option or file, exit 2,
no tree planned and nothing written."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from test_cli import assert_one_error_line, small_csv

import orchard.plan.pipeline as pipeline

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


@pytest.fixture
def no_tree_planned(monkeypatch: pytest.MonkeyPatch) -> None:
    """Planning any tree fails the test (the engine runs in this process)."""

    def planned(task: Any) -> Any:
        raise AssertionError(f"tree {task.tree.id} was planned before the input was refused")

    monkeypatch.setattr(pipeline, "run_task", planned)


def _params(folder: Path, text: str) -> list[str]:
    (folder / "params.toml").write_text(text, encoding="utf-8")
    return ["--params", str(folder / "params.toml")]


CASES: dict[str, tuple[Callable[[Path], list[str]], tuple[str, ...]]] = {
    "fleet larger than the world allows": (
        lambda f: ["plan", "demo", "--fleet", "1000"],
        ("--fleet", "1000"),
    ),
    "workers 0": (lambda f: ["plan", "demo", "--workers", "0"], ("--workers", "0")),
    "workers -2": (lambda f: ["plan", "demo", "--workers", "-2"], ("--workers", "-2")),
    "scheduler without dask": (
        lambda f: ["plan", "demo", "--scheduler", "tcp://127.0.0.1:8786"],
        ("--scheduler", "--engine dask"),
    ),
    "wood with a world": (
        lambda f: ["plan", "demo", "--wood", str(f / "trunk.ply")],
        ("--wood", "--apples"),
    ),
    "units with a world": (lambda f: ["plan", "demo", "--units", "cm"], ("--units", "cm")),
    "ground with a world": (
        lambda f: ["plan", "demo", "--ground-z", "250"],
        ("--ground-z", "250"),
    ),
    "ground mode with a world": (
        lambda f: ["plan", "demo", "--ground", "flat"],
        ("--ground", "flat"),
    ),
    "ground points with a world": (
        lambda f: ["plan", "demo", "--ground-csv", str(_ground_csv(f, "0,0,0\n"))],
        ("--ground-csv", "ground.csv"),
    ),
    "ground points not finite": (
        lambda f: _with_ground(f, "0,0,0\n100,0,inf\n"),
        ("ground.csv", "line 2", "finite"),
    ),
    "ground points of another place": (
        lambda f: _with_ground(f, "0,0,2500\n1000,0,2500\n0,1000,2600\n"),
        ("ground.csv", "lowest apple", "ground given"),
    ),
    "apples given as elevations": (
        lambda f: ["plan", "--apples", str(_elevation_csv(f))],
        ("high.csv", "above the ground", "--ground-z"),
    ),
    "params string for a number": (
        lambda f: ["plan", "demo", *_params(f, 'beta_m = "x"\n')],
        ("params.toml", "beta_m", "'x'"),
    ),
    "params bool for an integer": (
        lambda f: ["plan", "demo", *_params(f, "[plan]\nseed = true\n")],
        ("params.toml", "seed", "True"),
    ),
    "params string for a margin": (
        lambda f: ["plan", "demo", *_params(f, 'move_margin_m = "wide"\n')],
        ("params.toml", "move_margin_m", "'wide'"),
    ),
    "params stem allowance the validator refuses": (
        lambda f: ["plan", "demo", *_params(f, "stem_allowance_m = 0.2\n")],
        ("params.toml", "stem_allowance_m 0.2", "0.255 m", "at most 0.25 m"),
    ),
    "robot whose arm leaves most of an approach unchecked": (
        lambda f: ["plan", "demo", "--robot", str(_fat_arm(f))],
        ("fat.toml", "radius 0.2 m", "at most 0.25 m"),
    ),
    "params plan not a table": (
        lambda f: ["plan", "demo", *_params(f, "plan = 3\n")],
        ("params.toml", "[plan]"),
    ),
    "apples with ids as radii": (
        lambda f: ["plan", "--apples", str(_ids_csv(f))],
        ("ids.csv", "radius 1 m"),
    ),
}


def _fat_arm(folder: Path) -> Path:
    """The catalog robot with a 0.2 m arm radius."""
    text = (ROBOTS / "ur5-lift.toml").read_text(encoding="utf-8")
    path = folder / "fat.toml"
    path.write_text(text.replace("radius_m = 0.045", "radius_m = 0.2"), encoding="utf-8")
    return path


def _with_ground(folder: Path, text: str) -> list[str]:
    """``plan --apples`` of the small tree (cm) on the ground points ``text``."""
    ground = str(_ground_csv(folder, text))
    return ["plan", "--apples", str(small_csv(folder)), "--units", "cm", "--ground-csv", ground]


def _ground_csv(folder: Path, text: str) -> Path:
    path = folder / "ground.csv"
    path.write_text(text, encoding="utf-8")
    return path


def _elevation_csv(folder: Path) -> Path:
    path = folder / "high.csv"
    path.write_text("".join(f"{0.1 * i:.1f}, 0, {251 + 0.05 * i:.2f}\n" for i in range(1, 26)))
    return path


def _ids_csv(folder: Path) -> Path:
    path = folder / "ids.csv"
    path.write_text("".join(f"{0.1 * i:.1f}, 0, 1.5, {i}\n" for i in range(1, 26)))
    return path


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
@pytest.mark.usefixtures("no_tree_planned")
def test_refused_before_planning(case: str, cli: Callable[..., Any], tmp_path: Path) -> None:
    argv, names = CASES[case]
    out = tmp_path / "out"
    run = cli(*argv(tmp_path), "--out", str(out), "--quiet")
    assert_one_error_line(run, names)
    assert not out.exists()


@pytest.mark.usefixtures("no_tree_planned")
def test_fleet_limit_is_the_room_along_the_aisles(cli: Callable[..., Any], tmp_path: Path) -> None:
    """Per aisle as many robots as stand along it at the safety distance."""
    from orchard.fleet import load_robot
    from orchard.fleet.layout import AisleLayout, fleet_capacity
    from orchard.world import load_world

    layout = AisleLayout.from_world(load_world("demo"))
    room = fleet_capacity(layout, load_robot("ur5-lift").safety_distance_m)
    assert room >= 2 * layout.n_aisles
    run = cli("plan", "demo", "--fleet", str(room + 1), "--out", str(tmp_path / "o"), "--quiet")
    assert_one_error_line(run, (f"--fleet must be at most {room}", f"got {room + 1}"))


@pytest.mark.usefixtures("no_tree_planned")
@pytest.mark.parametrize(
    "text, names",
    [
        ("[plan]\nbeta_m = 2.5\n", ("beta_m 2.5 m is wider than the arm", "reach_m")),
        ("[plan]\nfleet = 1000\n", ("fleet must be at most", "got 1000")),
    ],
    ids=["beta_m", "fleet"],
)
def test_a_params_file_value_too_big_for_the_robot_or_world_names_the_file(
    cli: Callable[..., Any], tmp_path: Path, text: str, names: tuple[str, ...]
) -> None:
    params = tmp_path / "mine.toml"
    params.write_text(text, encoding="utf-8")
    run = cli("plan", "demo", "--params", str(params), "--out", str(tmp_path / "o"), "--quiet")
    assert_one_error_line(run, (str(params), *names))
    assert "--fleet" not in run.err and "--beta" not in run.err  # flags the user never gave


def test_free_standing_tree_takes_any_fleet(cli: Callable[..., Any], tmp_path: Path) -> None:
    argv = ["plan", "--apples", str(small_csv(tmp_path)), "--units", "cm", "--fleet", "9"]
    run = cli(*argv, "--out", str(tmp_path / "out"), "--workers", "1", "--quiet")
    assert run.code == 0, run.err


def test_no_arguments_print_usage_and_commands(cli: Callable[..., Any]) -> None:
    run = cli()
    assert run.code == 2 and run.out == ""
    for word in ("usage: orchard", "plan", "validate", "show", "worlds", "robots"):
        assert word in run.err


def test_version(cli: Callable[..., Any]) -> None:
    from orchard._version import __version__

    run = cli("--version")
    assert run.code == 0 and run.out.strip() == f"orchard {__version__}"


def test_help_shows_defaults_and_exit_codes(cli: Callable[..., Any]) -> None:
    run = cli("plan", "--help")
    assert run.code == 0
    text = " ".join(run.out.split())
    for shown in (
        "zoning method (default: cover)",
        "(default: 0)",
        "number of robots (default: 1)",
        "(default: m)",
        "(default: local)",
        "(default: ur5-lift)",
    ):
        assert shown in text, shown
    for code in ("0 success", "1 orchard validate", "2 bad input", "130 interrupted"):
        assert code in text, code


def test_tree_errors_name_the_table_and_file_once(cli: Callable[..., Any], tmp_path: Path) -> None:
    world = tmp_path / "world.toml"
    world.write_text('name = "x"\n[tree]\nform = "tall-spindle"\nn_apples = "many"\n')
    run = cli("plan", str(world), "--out", str(tmp_path / "out"), "--quiet")
    assert_one_error_line(run, ("n_apples", "'many'"))
    assert run.err.count("[tree]") == 1 and run.err.count("world.toml") == 1


def test_a_row_at_an_angle_from_the_command_line(cli: Callable[..., Any], tmp_path: Path) -> None:
    """An apple CSV (centimetres, map coordinates) of a 6 m hedge running 40 degrees from
    east, no wood: planned as a row in its frame, the summary says so, and the plan's
    apples are the file's."""
    import json

    import numpy as np

    rng = np.random.default_rng(2)
    along, across = rng.uniform(0.0, 6.0, 80), rng.normal(0.0, 0.2, 80)
    a = np.radians(40.0)
    x = 512_000.0 + along * np.cos(a) - across * np.sin(a)
    y = 5_400_000.0 + along * np.sin(a) + across * np.cos(a)
    z = rng.uniform(0.8, 2.6, 80)
    rows = [f"{100 * p:.1f},{100 * q:.1f},{100 * r:.1f}" for p, q, r in zip(x, y, z, strict=True)]
    csv = tmp_path / "hedge.csv"
    csv.write_text("x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")
    run = cli("plan", "--apples", str(csv), "--units", "cm", "--out", str(tmp_path / "out"),
              "--quiet")  # fmt: skip
    assert run.code == 0, run.err
    assert "degrees from the x axis (planned in their frame" in run.out
    plan = json.loads((tmp_path / "out" / "plan.json").read_text(encoding="utf-8"))
    assert plan["world"]["row_frame"]["heading_deg"] == pytest.approx(40.0, abs=2.0)
    assert plan["apples"][0]["xyz"] == [round(float(v) / 100.0, 9) for v in rows[0].split(",")]
    assert plan["metrics"]["unreachable"] == 0
