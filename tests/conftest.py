"""Shared fixtures: the CLI run in this process, and the catalog's UR5 robot."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pytest

from orchard.cli import main
from orchard.fleet import load_robot
from orchard.fleet.robot import Robot


@dataclass(frozen=True)
class CliRun:
    """Exit code and captured output of one ``orchard`` command."""

    code: int
    out: str
    err: str

    @property
    def out_lines(self) -> list[str]:
        return self.out.splitlines()

    @property
    def err_lines(self) -> list[str]:
        return self.err.splitlines()


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str]) -> Callable[..., CliRun]:
    """``cli("plan", "demo", ...)`` runs ``orchard.cli.main`` and captures its output."""

    def run(*argv: str) -> CliRun:
        capsys.readouterr()
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse usage errors
            code = int(exc.code or 0)
        captured = capsys.readouterr()
        return CliRun(code, captured.out, captured.err)

    return run


@pytest.fixture(scope="session")
def ur5() -> Robot:
    return load_robot("ur5-lift")
