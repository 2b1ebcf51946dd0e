"""`orchard view` and `orchard export`: what they write, and one line + exit 2 on bad input."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_view_save_and_export(cli: Callable, hand_dir: Path, tmp_path: Path) -> None:
    run = cli("view", str(hand_dir), "--save", str(tmp_path / "a.rrd"))
    assert run.code == 0 and run.out_lines == [f"wrote {tmp_path / 'a.rrd'}"]
    run = cli(
        "export", str(hand_dir), "--ros2", str(tmp_path / "a.mcap"), "--tasks", str(tmp_path / "t")
    )
    assert run.code == 0, run.err
    assert run.out_lines == [f"wrote {tmp_path / 'a.mcap'}", f"wrote {tmp_path / 't'}"]
    assert (tmp_path / "t" / "r0.csv").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["export", "{plan}"], "nothing to export: give --ros2 FILE.mcap and/or --tasks DIR"),
        (["export", "{plan}", "--ros2", "{tmp}/x.bag"], "the file name must end in .mcap"),
        (["view", "{plan}", "--save", "{tmp}/x.mp4"], "the file name must end in .rrd"),
        (["export", "{tmp}", "--ros2", "{tmp}/x.mcap"], "no plan here (plan.json is missing)"),
        (["view", "{tmp}/nowhere", "--save", "{tmp}/x.rrd"], "no such plan folder"),
        (["export", "{plan}", "--tasks", "{plan}"], "holds a plan"),
        (["export", "{plan}", "--ros2", "{tmp}/no/x.mcap"], "does not exist"),
    ],
)
def test_bad_input(cli: Callable, hand_dir: Path, tmp_path: Path, args: list, message: str) -> None:
    argv = [a.format(plan=hand_dir, tmp=tmp_path) for a in args]
    run = cli(*argv)
    assert run.code == 2
    assert len(run.err_lines) == 1 and message in run.err, run.err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_unknown_format_option(cli: Callable, hand_dir: Path) -> None:
    run = cli("export", str(hand_dir), "--gltf", "x.glb")
    assert run.code == 2 and "unrecognized arguments: --gltf" in run.err


@pytest.mark.parametrize(
    ("args", "hidden", "extra"),
    [
        (["view", "{plan}", "--save", "{tmp}/x.rrd"], ["rerun"], "view"),
        (["view", "{plan}"], ["rerun"], "view"),
        (["export", "{plan}", "--ros2", "{tmp}/x.mcap"], ["mcap", "mcap.reader"], "ros"),
    ],
)
def test_missing_extra(
    cli: Callable,
    hand_dir: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    args: list,
    hidden: list,
    extra: str,
) -> None:
    for module in hidden:
        monkeypatch.setitem(sys.modules, module, None)  # import fails as if not installed
    run = cli(*[a.format(plan=hand_dir, tmp=tmp_path) for a in args])
    assert run.code == 2 and len(run.err_lines) == 1
    assert f"pip install 'orchard[{extra}]'" in run.err
    assert list(tmp_path.iterdir()) == []


def test_base_install_does_not_pull_the_extras() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    base = " ".join(project["dependencies"])
    assert "rerun" not in base and "mcap" not in base
    assert project["optional-dependencies"]["view"] == ["rerun-sdk>=0.41,<0.42"]
    assert {"rerun-sdk>=0.41,<0.42", "mcap>=1.2"} <= set(project["optional-dependencies"]["test"])
    code = (
        "import sys, orchard, orchard.cli, orchard.export, orchard.export.rerun_view, "
        "orchard.export.ros2_bag, orchard.export.tasks_csv\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('rerun', 'mcap', 'mcap_ros2')]\n"
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
