"""Write a plan's output folder: plan.json, the obstacle mesh and the summary."""

from __future__ import annotations

from pathlib import Path

from orchard.plan.planfile import OBSTACLES_FILE, plan_json, write_output
from orchard.plan.results import Plan
from orchard.report.summary import summary_markdown
from orchard.world.export import write_obstacles


def write_plan(plan: Plan, out_dir: str | Path, *, keep: tuple[str, ...] = ()) -> Path:
    """Write ``out_dir`` atomically: either every file is there or the folder is untouched.
    Entries named in ``keep`` that already exist in ``out_dir`` are carried over."""
    text = plan_json(plan)
    files = {
        "plan.json": lambda p: p.write_text(text, encoding="utf-8"),
        OBSTACLES_FILE: lambda p: write_obstacles(plan.world, p),
        "summary.md": lambda p: p.write_text(summary_markdown(plan), encoding="utf-8"),
    }
    return write_output(out_dir, files, keep=keep)
