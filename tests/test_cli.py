"""The ``orchard`` command: the error contract on bad input, the catalogs, a CSV plan.

Error contract: every bad input gives exit code 2 and exactly one line on stderr
that names the offending file (where there is one) and the problem, no
traceback, and no output folder (an existing one is left untouched).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh

from orchard.validate import validate_plan

APPLES_CM = np.round(
    np.array([0.0, 0.0, 150.0])
    + np.random.default_rng(3).uniform([-60.0, -60.0, -50.0], [60.0, 60.0, 50.0], size=(14, 3)),
    2,
)
GOOD_WORLD = """name = "tiny"
seed = 1

[orchard]
rows = 1
trees_per_row = 1
row_spacing_m = 3.5
tree_spacing_m = 1.0
form = "tall-spindle"
"""
GOOD_ROBOT = (Path(__file__).resolve().parents[1] / "robots" / "ur5-lift.toml").read_text()


def write_csv(path: Path, rows: list[str]) -> Path:
    path.write_text("\n".join(["x, y, z", *rows]) + "\n", encoding="utf-8")
    return path


def small_csv(folder: Path) -> Path:
    """14 apples in centimetres around (0, 0, 1.5 m)."""
    return write_csv(folder / "small.csv", [", ".join(f"{v:.2f}" for v in p) for p in APPLES_CM])


@dataclass(frozen=True)
class Case:
    """A bad command: ``argv(folder)`` builds its files in ``folder`` and returns the
    arguments; ``names`` must appear in the error line (file names, bad values)."""

    argv: Callable[[Path], list[str]]
    names: tuple[str, ...]


def _world_file(text: str) -> Callable[[Path], list[str]]:
    def argv(folder: Path) -> list[str]:
        (folder / "world.toml").write_text(text, encoding="utf-8")
        return ["plan", str(folder / "world.toml")]

    return argv


def _robot_file(text: str | None) -> Callable[[Path], list[str]]:
    def argv(folder: Path) -> list[str]:
        if text is not None:
            (folder / "robot.toml").write_text(text, encoding="utf-8")
        robot = str(folder / "robot.toml")
        return ["plan", "--apples", str(small_csv(folder)), "--units", "cm", "--robot", robot]

    return argv


def _csv_rows(rows: list[str] | None, raw: str | None = None) -> Callable[[Path], list[str]]:
    def argv(folder: Path) -> list[str]:
        path = folder / "apples.csv"
        if raw is not None:
            path.write_text(raw, encoding="utf-8")
        elif rows is not None:
            write_csv(path, rows)
        return ["plan", "--apples", str(path)]

    return argv


def _small(*extra: str) -> Callable[[Path], list[str]]:
    def argv(folder: Path) -> list[str]:
        return ["plan", "--apples", str(small_csv(folder)), "--units", "cm", *extra]

    return argv


def _garbage_wood(folder: Path) -> list[str]:
    (folder / "wood.ply").write_bytes(bytes(range(256)) * 8)
    return _small("--wood", str(folder / "wood.ply"))(folder)


BAD_INPUT: dict[str, Case] = {
    "world file missing": Case(lambda f: ["plan", str(f / "nowhere.toml")], ("nowhere.toml",)),
    "world TOML syntax error": Case(
        _world_file('name = "x\n[orchard\nrows = 2\n'), ("world.toml",)
    ),
    "world unknown key": Case(_world_file(GOOD_WORLD + "colour = 3\n"), ("world.toml", "colour")),
    "world top-level unknown key": Case(
        _world_file('flavour = "sweet"\n' + GOOD_WORLD), ("world.toml", "flavour")
    ),
    "unknown catalog world": Case(lambda f: ["plan", "no-such-world"], ("no-such-world",)),
    "robot file missing": Case(_robot_file(None), ("robot.toml",)),
    "robot TOML syntax error": Case(_robot_file("[arm\nreach_m = 0.8\n"), ("robot.toml",)),
    "robot unknown key": Case(_robot_file(GOOD_ROBOT + "colour = 3\n"), ("robot.toml", "colour")),
    "unknown catalog robot": Case(
        lambda f: [*_small()(f), "--robot", "no-such-robot"], ("no-such-robot",)
    ),
    "CSV missing": Case(_csv_rows(None), ("apples.csv",)),
    "CSV not a number": Case(_csv_rows(["1, 2, 3", "1, two, 3"]), ("apples.csv", "two")),
    "CSV NaN": Case(_csv_rows(["1, 2, 3", "1, nan, 3"]), ("apples.csv", "nan")),
    "CSV inf": Case(_csv_rows(["1, 2, 3", "inf, 2, 3"]), ("apples.csv", "inf")),
    "CSV empty file": Case(_csv_rows(None, raw=""), ("apples.csv",)),
    "CSV header only": Case(_csv_rows([]), ("apples.csv",)),
    "beta 0": Case(_small("--beta", "0"), ("beta",)),
    "beta -1": Case(_small("--beta", "-1"), ("beta",)),
    "beta not a number": Case(_small("--beta", "wide"), ("beta", "wide")),
    "beta wider than the arm": Case(_small("--beta", "1e9"), ("beta", "1e+09", "reach_m")),
    "wood mesh garbage": Case(_garbage_wood, ("wood.ply",)),
    "wood mesh missing": Case(lambda f: _small("--wood", str(f / "gone.ply"))(f), ("gone.ply",)),
    "unit furlong": Case(
        lambda f: ["plan", "--apples", str(small_csv(f)), "--units", "furlong"],
        ("small.csv", "furlong"),
    ),
    "neither world nor apples": Case(lambda f: ["plan"], ("--apples",)),
}


def assert_one_error_line(run: Any, names: tuple[str, ...]) -> None:
    assert run.code == 2, (run.code, run.err)
    assert len(run.err_lines) == 1, run.err
    line = run.err_lines[0]
    assert "Traceback" not in run.err
    for name in names:
        assert name in line, (name, line)
    assert run.out == ""


@pytest.mark.parametrize("case", list(BAD_INPUT), ids=list(BAD_INPUT))
def test_bad_input_one_line_exit_2_no_output(
    case: str, cli: Callable[..., Any], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    argv = BAD_INPUT[case].argv(tmp_path)
    run = cli(*argv, "--out", str(out), "--workers", "1", "--quiet")
    assert_one_error_line(run, BAD_INPUT[case].names)
    assert not out.exists()


@pytest.mark.parametrize("case", list(BAD_INPUT), ids=list(BAD_INPUT))
def test_bad_input_leaves_existing_output_untouched(
    case: str, cli: Callable[..., Any], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    (out / ".trees").mkdir(parents=True)
    (out / "plan.json").write_text("{}\n")
    (out / ".trees" / "t0.pkl").write_bytes(b"kept")
    before = sorted((p.relative_to(out), p.read_bytes()) for p in out.rglob("*") if p.is_file())
    run = cli(*BAD_INPUT[case].argv(tmp_path), "--out", str(out), "--workers", "1", "--quiet")
    assert run.code == 2
    after = sorted((p.relative_to(out), p.read_bytes()) for p in out.rglob("*") if p.is_file())
    assert after == before


def test_bad_input_in_a_real_process(tmp_path: Path) -> None:
    """The installed entry point keeps the contract too (exit status of the process)."""
    out = tmp_path / "out"
    csv = write_csv(tmp_path / "apples.csv", ["1, 2, 3", "1, 2, x"])
    proc = subprocess.run(
        [sys.executable, "-m", "orchard.cli", "plan", "--apples", str(csv), "--out", str(out)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1, proc.stderr
    assert "apples.csv" in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()


def test_worlds_lists_the_catalog(cli: Callable[..., Any]) -> None:
    run = cli("worlds")
    assert run.code == 0 and run.err == ""
    names = {line.split()[0] for line in run.out_lines if line.strip()}
    assert {"demo", "paper-tree", "tall-spindle-block", "fruiting-wall-block"} <= names
    assert all(len(line.split()) > 1 for line in run.out_lines), "every world has a description"


def test_robots_lists_the_catalog(cli: Callable[..., Any]) -> None:
    run = cli("robots")
    assert run.code == 0 and run.err == ""
    names = {line.split()[0] for line in run.out_lines if line.strip()}
    assert {"ur5-lift", "cartesian"} <= names


@pytest.mark.parametrize("wood", [False, True], ids=["apples only", "with wood mesh"])
def test_plan_from_csv_in_cm(cli: Callable[..., Any], tmp_path: Path, wood: bool) -> None:
    out = tmp_path / "plan"
    argv = ["plan", "--apples", str(small_csv(tmp_path)), "--units", "cm"]
    if wood:  # a trunk 12 cm across, 2.5 m tall, in centimetres like the apples
        trunk = trimesh.creation.cylinder(radius=6.0, height=250.0)
        trunk.apply_translation([0.0, 0.0, 125.0])
        trunk.export(tmp_path / "trunk.ply")
        argv += ["--wood", str(tmp_path / "trunk.ply")]
    run = cli(*argv, "--out", str(out), "--workers", "1", "--quiet")
    assert run.code == 0, run.err
    assert (out / "plan.json").is_file() and (out / "obstacles.ply").is_file()
    assert "zones" in run.out and "makespan" in run.out
    plan = json.loads((out / "plan.json").read_text())
    xyz = np.array([a["xyz"] for a in plan["apples"]])
    np.testing.assert_allclose(xyz, APPLES_CM / 100.0, atol=1e-6)  # cm became metres
    assert validate_plan(out) == []
    check = cli("validate", str(out))
    assert check.code == 0 and check.err == ""
    assert len(check.out_lines) == 1 and "valid" in check.out


def test_quiet_silences_progress(cli: Callable[..., Any], tmp_path: Path) -> None:
    argv = ["plan", "--apples", str(small_csv(tmp_path)), "--units", "cm", "--workers", "1"]
    loud = cli(*argv, "--out", str(tmp_path / "loud"))
    assert loud.code == 0 and "trees planned" in loud.err
    quiet = cli(*argv, "--out", str(tmp_path / "quiet"), "--quiet")
    assert quiet.code == 0 and quiet.err == ""


def _interrupted_inside_a_kernel(_: object) -> int:
    """What a Ctrl-C inside a compiled kernel's dispatcher looks like to Python."""
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as exc:
        raise SystemError(
            "CPUDispatcher(<function _file>) returned a result with an exception set"
        ) from exc


def test_a_ctrl_c_turned_into_a_system_error_is_one_line(
    cli: Callable[..., Any], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import orchard.cli

    monkeypatch.setattr(orchard.cli, "_cmd_validate", _interrupted_inside_a_kernel)
    run = cli("validate", str(tmp_path))
    assert run.code == 130
    assert run.err_lines == ["orchard: interrupted"]


def test_other_system_errors_are_not_taken_for_a_ctrl_c(
    cli: Callable[..., Any], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import orchard.cli

    def broken(_: object) -> int:
        raise SystemError("a real bug")

    monkeypatch.setattr(orchard.cli, "_cmd_validate", broken)
    with pytest.raises(SystemError, match="a real bug"):
        cli("validate", str(tmp_path))
