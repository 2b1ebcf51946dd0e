"""Write a plan's output folder: plan.json, the obstacle mesh, the summary, the pictures."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from orchard.digest import file_sha256
from orchard.output.folder import write_output
from orchard.plan.planfile import OBSTACLES_FILE, write_plan_json
from orchard.plan.results import Plan
from orchard.report.summary import summary_markdown
from orchard.world.export import write_obstacles


def draw_pictures(plan: Plan, folder: Path) -> list[Path]:
    """The pictures of ``plan``, drawn from the plan file just written in ``folder`` (as
    ``orchard show`` reads it) and from the world's wood tree by tree (never the whole
    obstacle mesh). matplotlib is imported here, only when pictures are drawn."""
    from orchard.plan_reader import read_plan
    from orchard.report.draw_data import index_plan
    from orchard.report.pictures import write_pictures
    from orchard.report.wood import WorldWood

    # The dict lives only while indexing; its structure is the writer's own, not re-checked.
    index = index_plan(read_plan(folder), check=False)
    return write_pictures({}, WorldWood(plan.world), folder, index=index)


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
    ``plan.json`` is written in one pass (:func:`~orchard.plan.planfile.write_plan_json`),
    after the obstacle file, whose sha256 it records (``obstacles_sha256``);
    the pictures are drawn by :func:`draw_pictures`. ``extra`` maps more file names to
    writers (called with the path)."""

    def draw_and_summarise(folder: Path) -> None:
        names = [p.name for p in draw_pictures(plan, folder)] if pictures else []
        (folder / "summary.md").write_text(summary_markdown(plan, names), encoding="utf-8")

    files = {  # the obstacle file first: the plan records its sha256
        OBSTACLES_FILE: lambda p: write_obstacles(plan.world, p),
        "plan.json": lambda p: write_plan_json(
            plan, p, obstacles_sha256=file_sha256(p.parent / OBSTACLES_FILE)
        ),
        **(extra or {}),
    }
    return write_output(out_dir, files, keep=keep, then=draw_and_summarise)
