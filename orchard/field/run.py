"""``orchard simulate`` and ``orchard replan`` as library calls: read, compute, write safely."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from orchard.engine.local import LocalEngine
from orchard.errors import InputError
from orchard.field.events import Event, events_text
from orchard.field.replan import Continuation, continuation
from orchard.field.simulate import FieldModel, simulate_plan
from orchard.output.continuation import write_continuation
from orchard.output.folder import check_out_dir
from orchard.plan_reader import obstacles_path, read_plan, require_structure


def _check_new_file(out: str | Path) -> Path:
    path = Path(out)
    if path.exists() or path.is_symlink():
        raise InputError(
            f"--out {str(out)!r} exists; give a new file name (orchard never overwrites)"
        )
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"--out {str(out)!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"--out {str(out)!r}: no permission to write in {str(parent)!r}")
    return path


def _write_new_file(path: Path, text: str) -> None:
    """Write ``path`` whole or not at all (a temporary sibling, then a link: never replaces)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.orchard-tmp-", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        try:
            os.link(tmp, path)
        except FileExistsError:
            raise InputError(f"--out {str(path)!r} appeared meanwhile; nothing written") from None
        except OSError as exc:
            raise InputError(f"cannot write events: {exc.strerror or exc}", path) from None
    finally:
        os.unlink(tmp)


def run_simulate(plan_dir: str | Path, out: str | Path, model: FieldModel) -> list[Event]:
    """Simulate the plan in ``plan_dir`` and write the events to the new file ``out``."""
    path = _check_new_file(out)
    plan = read_plan(plan_dir)
    require_structure(plan, full=True)
    events = simulate_plan(plan, model)
    _write_new_file(path, events_text(events))
    return events


@dataclass(frozen=True, eq=False)
class ReplanResult:
    continuation: Continuation
    out_dir: Path


def run_replan(
    plan_dir: str | Path,
    events: str | Path,
    at_s: float,
    out_dir: str | Path,
    *,
    world: str | None = None,
    robot: str | None = None,
    workers: int | None = 1,
    pictures: bool = True,
    rezone: str = "quick",
) -> ReplanResult:
    """The continuation of ``plan_dir`` from ``at_s``, written to ``out_dir``."""
    out = check_out_dir(out_dir)
    if out == Path(os.path.abspath(plan_dir)):
        raise InputError(f"--out {str(out_dir)!r} is the plan folder itself; give a new folder")
    plan = read_plan(plan_dir)
    mesh = obstacles_path(plan_dir, plan)
    if not mesh.is_file():
        raise InputError("obstacle mesh named by the plan is missing", mesh)
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InputError(f"--workers must be a positive integer, got {workers!r}")
    result = continuation(
        plan_dir,
        events,
        at_s,
        world=world,
        robot_file=robot,
        engine=LocalEngine(workers),
        rezone=rezone,
    )
    written = write_continuation(
        result.data, result.events_text, plan_dir, out_dir, pictures=pictures, parent=plan
    )
    return ReplanResult(result, written)
