"""Write a continuation plan's folder (``orchard replan``): the same rules as any plan folder.

``plan.json`` (with ``parent`` and ``done``), the parent's obstacle mesh (its bytes,
unchanged), the events the continuation was made from (``events.jsonl``, whose
sha256 the plan records), a short summary and the pictures, written atomically
into a new, empty or orchard-written folder (:mod:`orchard.output.folder`).
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from orchard.output.folder import write_output
from orchard.plan.planfile import dumps_plan
from orchard.plan_reader import obstacles_path

EVENTS_FILE = "events.jsonl"


def _summary(data: dict[str, Any], pictures: list[str]) -> str:
    m = data["metrics"]
    parent = data["parent"]
    lines = [
        f"# Continuation of {parent['folder']} from {parent['at_s']:g} s",
        "",
        f"- done by then: {len(data['done'])} apples; to pick: "
        f"{sum(len(s['picks']) for r in data['robots'] for s in r['route'])}; "
        f"unreachable: {len(data['unreachable'])}",
        f"- makespan {m['makespan_s']:.1f} s (lower bound {m['makespan_lower_bound_s']:.1f} s)",
        "",
        "| robot | steps | finish (s) |",
        "|---|---|---|",
    ]
    lines += [f"| {r['id']} | {len(r['route'])} | {r['finish_s']:.1f} |" for r in data["robots"]]
    lines += [""] + [f"![{p}]({p})" for p in pictures]
    return "\n".join(lines) + "\n"


def write_continuation(
    data: dict[str, Any],
    events_text: str,
    parent_dir: str | Path,
    out_dir: str | Path,
    *,
    pictures: bool = True,
    parent: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``out_dir`` (new, empty or orchard's) atomically; see the module docstring.
    With the ``parent`` plan's data, the Gantt chart shows its schedule up to T in grey."""
    text = dumps_plan(data)
    mesh = obstacles_path(parent_dir, data)

    def draw_and_summarise(folder: Path) -> None:
        names: list[str] = []
        if pictures:  # matplotlib is imported only when pictures are drawn
            from orchard.report.gantt import draw_gantt
            from orchard.report.pictures import GANTT, load_plan_obstacles, write_pictures

            drawn = write_pictures(data, load_plan_obstacles(folder, data), folder)
            names = [p.name for p in drawn]
            if parent is not None:
                draw_gantt(data, folder / GANTT, past=parent)
        (folder / "summary.md").write_text(_summary(data, names), encoding="utf-8")

    files = {
        "plan.json": lambda p: p.write_text(text, encoding="utf-8"),
        str(data["obstacles"]): lambda p: shutil.copyfile(mesh, p),
        EVENTS_FILE: lambda p: p.write_text(events_text, encoding="utf-8"),
    }
    return write_output(out_dir, files, then=draw_and_summarise)
