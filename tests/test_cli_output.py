"""Output folders are sacred: ``--out`` replaces only a folder orchard wrote.

Anything else (a user's folder with files, a file, ``.``, a parent orchard may
not write) is refused with exit 2 and one line naming the folder, touching
nothing. Errors leave no ``.trees/`` and no temporary folders; temporary
folders of a killed run are removed by the next run on the same ``--out``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from test_cli import assert_one_error_line, small_csv

from orchard.errors import PlanningError
from orchard.output import folder as out_folder

ROOT = Path(__file__).resolve().parents[1]


def snapshot(folder: Path) -> list[tuple[str, bytes]]:
    """Every entry below ``folder`` (folders too) with its bytes."""
    return sorted(
        (str(p.relative_to(folder)), p.read_bytes() if p.is_file() else b"<dir>")
        for p in folder.rglob("*")
    )


def plan_argv(folder: Path, out: Path | str) -> list[str]:
    csv = small_csv(folder)
    return ["plan", "--apples", str(csv), "--units", "cm", "--out", str(out), "--workers", "1"]


def plan(cli: Callable[..., Any], folder: Path, out: Path | str, *extra: str) -> Any:
    return cli(*plan_argv(folder, out), "--quiet", *extra)


def test_foreign_folder_is_refused_and_untouched(cli: Callable[..., Any], tmp_path: Path) -> None:
    mine = tmp_path / "my files"
    (mine / "photos").mkdir(parents=True)
    (mine / "notes.txt").write_text("keep me")
    (mine / "photos" / "a.jpg").write_bytes(b"\xff\xd8")
    before = snapshot(mine)
    run = plan(cli, tmp_path, mine)
    assert_one_error_line(run, ("my files", "--out"))
    assert snapshot(mine) == before


def test_plan_json_alone_does_not_make_a_folder_orchards(
    cli: Callable[..., Any], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text("{}\n")
    before = snapshot(out)
    assert plan(cli, tmp_path, out).code == 2
    assert snapshot(out) == before


def test_existing_file_is_refused(cli: Callable[..., Any], tmp_path: Path) -> None:
    target = tmp_path / "result.txt"
    target.write_text("not a folder")
    run = plan(cli, tmp_path, target)
    assert_one_error_line(run, ("result.txt",))
    assert target.read_text() == "not a folder"


def test_current_folder_is_refused(
    cli: Callable[..., Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    argv = plan_argv(work, ".")
    monkeypatch.chdir(work)
    before = snapshot(work)
    run = cli(*argv, "--quiet")
    assert_one_error_line(run, ("'.'",))
    assert snapshot(work) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["work"]


def test_empty_folder_is_used_and_orchards_own_folder_replaced(
    cli: Callable[..., Any], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    first = plan(cli, tmp_path, out)
    assert first.code == 0, first.err
    assert (out / "plan.json").is_file()
    assert (out / out_folder.MARKER).read_text().strip() == out_folder.MARKER_TAG
    text = (out / "plan.json").read_bytes()
    again = plan(cli, tmp_path, out)
    assert again.code == 0, again.err
    assert (out / "plan.json").read_bytes() == text
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


@pytest.fixture
def unwritable_parent() -> Iterator[Path]:
    """A folder nobody but root may write in (outside pytest's private tmp folder)."""
    top = Path(tempfile.mkdtemp(prefix="orchard-ro-"))
    top.chmod(0o755)
    parent = top / "locked"
    parent.mkdir()
    shutil.copy(ROOT / "worlds" / "demo.toml", top / "demo.toml")
    parent.chmod(0o555)
    try:
        yield parent
    finally:
        parent.chmod(0o755)
        shutil.rmtree(top)


def test_parent_that_cannot_be_written_is_refused(unwritable_parent: Path) -> None:
    """Run as an unprivileged user (root may write anywhere): one line, exit 2."""
    out = unwritable_parent / "out"
    argv = [sys.executable, "-m", "orchard.cli", "plan", "demo", "--out", str(out), "--quiet"]
    if os.geteuid() == 0:
        argv = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *argv]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HOME": "/tmp", "MPLCONFIGDIR": "/tmp"}
    proc = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=120, cwd="/tmp")
    assert proc.returncode == 2, proc.stderr
    assert len(proc.stderr.splitlines()) == 1, proc.stderr
    assert "locked" in proc.stderr and "Traceback" not in proc.stderr
    assert list(unwritable_parent.iterdir()) == []


def test_error_after_planning_started_leaves_nothing(
    cli: Callable[..., Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import orchard.plan.pipeline as pipeline

    def fail(*args: Any, **kwargs: Any) -> Any:
        raise PlanningError("the fleet stage failed on purpose")

    monkeypatch.setattr(pipeline, "fleet_routes", fail)
    out = tmp_path / "new" / "out"
    run = plan(cli, tmp_path, out)
    assert_one_error_line(run, ("on purpose",))
    assert not (tmp_path / "new").exists()


def test_error_in_an_existing_empty_folder_leaves_it_empty(
    cli: Callable[..., Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import orchard.plan.pipeline as pipeline

    def fail(*args: Any, **kwargs: Any) -> Any:
        raise PlanningError("the fleet stage failed on purpose")

    monkeypatch.setattr(pipeline, "fleet_routes", fail)
    out = tmp_path / "out"
    out.mkdir()
    assert plan(cli, tmp_path, out).code == 2
    assert list(out.iterdir()) == []


def test_interrupt_keeps_trees_for_resume(
    cli: Callable[..., Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import orchard.plan.pipeline as pipeline

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        raise KeyboardInterrupt

    real = pipeline.fleet_routes
    monkeypatch.setattr(pipeline, "fleet_routes", interrupted)
    out = tmp_path / "out"
    run = plan(cli, tmp_path, out)
    assert run.code == 130 and run.err_lines == ["orchard: interrupted"]
    assert sorted(p.name for p in (out / ".trees").iterdir()) == ["t0.json"]
    assert not (out / "plan.json").exists()
    monkeypatch.setattr(pipeline, "fleet_routes", real)
    resumed = cli(*plan_argv(tmp_path, out), "--resume")
    assert resumed.code == 0, resumed.err
    assert "resumed 1 tree(s)" in resumed.err
    assert (out / "plan.json").is_file()


def _stale(out: Path, pid: int, marked: bool, kind: str = "tmp", tag: str = "x1y2") -> Path:
    folder = out.parent / f".{out.name}.orchard-{kind}-{pid}-{tag}"
    folder.mkdir()
    (folder / "plan.json").write_text("{}\n")
    if marked:
        out_folder.write_marker(folder)
    return folder


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_temporary_folders_of_a_killed_run_are_cleaned(
    cli: Callable[..., Any], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    dead = _dead_pid()
    killed = [_stale(out, dead, True), _stale(out, dead, True, kind="old")]
    lookalike = _stale(out, dead, False, tag="z3")  # no marker: not orchard's, kept
    running = _stale(out, os.getppid(), True)  # its writer is alive: kept
    other = _stale(tmp_path / "other", dead, True)  # beside another output: kept
    run = plan(cli, tmp_path, out)
    assert run.code == 0, run.err
    assert not any(p.exists() for p in killed)
    assert lookalike.exists() and running.exists() and other.exists()


def test_symbolic_link_is_refused(cli: Callable[..., Any], tmp_path: Path) -> None:
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "link").symlink_to(real)
    run = plan(cli, tmp_path, tmp_path / "link")
    assert_one_error_line(run, ("link", "symbolic link"))
    assert list(real.iterdir()) == []


def test_interrupt_before_any_tree_finished_leaves_no_folder(
    cli: Callable[..., Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import orchard.plan.pipeline as pipeline

    def interrupted(task: Any) -> Any:
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "run_task", interrupted)
    out = tmp_path / "new" / "out"
    run = plan(cli, tmp_path, out)
    assert run.code == 130 and run.err_lines == ["orchard: interrupted"]
    assert not (tmp_path / "new").exists()
