"""Write a plan's output folder: plan.json, the obstacle mesh, the summary, the pictures."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from orchard.output.folder import write_output
from orchard.plan.planfile import OBSTACLES_FILE, dumps_plan, plan_to_dict
from orchard.plan.results import Plan
from orchard.report.pictures import load_plan_obstacles, write_pictures
from orchard.report.summary import summary_markdown
from orchard.world.export import write_obstacles


def write_plan(
    plan: Plan,
    out_dir: str | Path,
    *,
    keep: tuple[str, ...] = (),
    pictures: bool = True,
    extra: Mapping[str, Callable[[Path], object]] | None = None,
) -> Path:
    """Write ``out_dir`` atomically: either every file is there or the folder is untouched.
    ``out_dir`` must be new, empty or a folder orchard wrote (see ``folder``).
    Entries named in ``keep`` that already exist in ``out_dir`` are carried over.
    The pictures are drawn from the written plan and obstacle file, as ``orchard show``
    would draw them. ``extra`` maps more file names to writers (called with the path)."""
    data = plan_to_dict(plan)
    text = dumps_plan(data)

    def draw_and_summarise(folder: Path) -> None:
        drawn = write_pictures(data, load_plan_obstacles(folder, data), folder) if pictures else []
        names = [p.name for p in drawn]
        (folder / "summary.md").write_text(summary_markdown(plan, names), encoding="utf-8")

    files = {
        "plan.json": lambda p: p.write_text(text, encoding="utf-8"),
        OBSTACLES_FILE: lambda p: write_obstacles(plan.world, p),
        **(extra or {}),
    }
    return write_output(out_dir, files, keep=keep, then=draw_and_summarise)
