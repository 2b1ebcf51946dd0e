"""Per-robot task files: one plain CSV per robot, one row per pick, for controllers without ROS.

Columns (metres, seconds of plan time; see ``docs/export.md``):
``step, zone, unit, base_x_m, base_y_m, shoulder_x_m, shoulder_y_m, shoulder_z_m,
step_start_s, step_end_s, pick, apple, apple_x_m, apple_y_m, apple_z_m, pick_start_s,
pick_end_s``. The shoulder is the zone centre the arm works from; ``pick`` counts the
picks of the step from 1; ``pick_start_s`` is when the arm tip leaves for the apple,
``pick_end_s`` when the apple is off the tree. A step without picks has one row with
the apple fields empty.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

from orchard.errors import InputError
from orchard.export.timeline import PlanTimeline, RobotTimeline
from orchard.output.folder import check_out_dir, write_output
from orchard.plan_reader import PLAN_FILE

COLUMNS = (
    "step",
    "zone",
    "unit",
    "base_x_m",
    "base_y_m",
    "shoulder_x_m",
    "shoulder_y_m",
    "shoulder_z_m",
    "step_start_s",
    "step_end_s",
    "pick",
    "apple",
    "apple_x_m",
    "apple_y_m",
    "apple_z_m",
    "pick_start_s",
    "pick_end_s",
)


def _f(v: float) -> str:
    return f"{float(v):.6f}"


def robot_rows(robot: RobotTimeline) -> list[list[str]]:
    rows = []
    for s in robot.steps:
        head = [str(s.index), s.zone, s.unit, _f(s.base_xy[0]), _f(s.base_xy[1])]
        head += [_f(v) for v in s.center] + [_f(s.start_s), _f(s.end_s)]
        if not s.picks:
            rows.append(head + [""] * 7)
        leave = s.move_end_s
        for k, p in enumerate(s.picks):
            rows.append(
                head + [str(k + 1), p.apple, *(_f(v) for v in p.xyz), _f(leave), _f(p.done_s)]
            )
            leave = p.done_s
    return rows


def _writer(robot: RobotTimeline) -> Callable[[Path], object]:
    def write(path: Path) -> None:
        with path.open("w", encoding="utf-8", newline="") as f:
            out = csv.writer(f, lineterminator="\n")
            out.writerow(COLUMNS)
            out.writerows(robot_rows(robot))

    return write


def _as_tasks_error(exc: InputError) -> InputError:
    return InputError(exc.problem.replace("--out", "--tasks", 1), exc.source)


def check_tasks_dir(plan_dir: str | Path, out_dir: str | Path) -> Path:
    """One-line :class:`InputError` unless orchard may write the task folder: new, empty
    or one orchard wrote (``orchard/output/folder.py``), and not a plan folder."""
    out = Path(out_dir)
    if out.resolve() == Path(plan_dir).resolve() or (out / PLAN_FILE).exists():
        raise InputError(f"--tasks {str(out_dir)!r} holds a plan; give a folder of its own")
    try:
        return check_out_dir(out)
    except InputError as exc:
        raise _as_tasks_error(exc) from None


def write_tasks(timeline: PlanTimeline, out_dir: str | Path) -> Path:
    """``out_dir/<robot>.csv`` for every robot, written as one orchard output folder."""
    check_tasks_dir(timeline.folder, out_dir)
    files = {f"{r.id}.csv": _writer(r) for r in timeline.robots}
    try:
        return write_output(out_dir, files)
    except InputError as exc:
        raise _as_tasks_error(exc) from None
