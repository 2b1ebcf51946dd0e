"""Write a plan's output folder: plan.json, the obstacle mesh, the summary, the pictures.

A large world's folder is written by this process and one helper process side by side
(both cores of a laptop): the helper writes the obstacle file and its digest while this
process writes ``plan.json`` (the digest is its last field), then draws the top view
and the tree while this process writes the 3D scene and draws the Gantt chart (the
halves take about the same time on the farm). The files are the same bytes either way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING

from orchard.digest import file_sha256
from orchard.output.folder import write_output
from orchard.plan.planfile import OBSTACLES_FILE, write_plan_json
from orchard.plan.results import Plan
from orchard.report.summary import summary_markdown
from orchard.world.export import write_obstacles
from orchard.world.tree import World

if TYPE_CHECKING:
    from orchard.report.draw_data import PlanIndex

# Worlds of at least this many trees are written beside a helper process (its start
# costs 0.1-0.3 s with the planner's fork server running; the farm's 720 trees save
# about 0.9 s of 5.0, medians, docs/output.md); smaller ones in this process alone.
HELPER_MIN_TREES = 60


def _index(folder: Path) -> PlanIndex:
    """The pictures' index of the plan file just written in ``folder`` (read as
    ``orchard show`` reads it)."""
    from orchard.plan_reader import read_plan
    from orchard.report.draw_data import index_plan

    # The dict lives only while indexing; its structure is the writer's own, not re-checked.
    return index_plan(read_plan(folder), check=False)


def _obstacles_and_digest(world: World, path: Path) -> str:
    """The obstacle file, and its sha256 (the helper's first job)."""
    write_obstacles(world, path)
    return file_sha256(path)


def _import_drawing() -> None:
    """The helper's job while this process still writes plan.json: import matplotlib and
    the pictures' modules (about 0.6 s), so that the drawing starts at once."""
    import orchard.report.pictures  # noqa: F401


def _drawings(world: World, folder: Path) -> list[Path]:
    """The top view and the tree's PNG, from the plan file just written (the helper's
    second job; this process draws the Gantt chart)."""
    from orchard.report.pictures import write_drawings
    from orchard.report.wood import WorldWood

    return write_drawings({}, WorldWood(world), folder, index=_index(folder), gantt=False)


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
    In this order: the obstacle file; ``plan.json``, in one pass
    (:func:`~orchard.plan.planfile.write_plan_json`), recording the obstacle file's
    sha256 (``obstacles_sha256``); ``extra`` (more file names mapped to writers, called
    with the path); the pictures, drawn from the plan file just written and the world's
    wood tree by tree (never the whole obstacle mesh; matplotlib is imported only
    then); ``summary.md``. A world of :data:`HELPER_MIN_TREES` trees or more is written
    beside a helper process (see the module docstring)."""

    def write(folder: Path) -> None:
        if len(plan.world.trees) < HELPER_MIN_TREES:
            _write_files(plan, folder, pictures, extra, None)
            return
        from orchard.engine.local import new_pool, stop_pool

        pool = new_pool(__name__)
        try:
            _write_files(plan, folder, pictures, extra, pool)
        except BaseException:  # ended before the folder is removed: nothing writes after
            stop_pool(pool)
            raise
        pool.shutdown(wait=True)

    return write_output(out_dir, {}, keep=keep, then=write)


def _write_files(
    plan: Plan,
    folder: Path,
    pictures: bool,
    extra: Mapping[str, Callable[[Path], object]] | None,
    pool: ProcessPoolExecutor | None,
) -> None:
    """:func:`write_plan`'s files in ``folder``; with a ``pool`` (one helper process) the
    obstacle file and the PNGs are the helper's, made while this process writes
    ``plan.json`` and ``scene.glb``."""
    from orchard.engine.local import submit

    path = folder / OBSTACLES_FILE
    if pool is None:
        digest: str | Callable[[], str] = _obstacles_and_digest(plan.world, path)
    else:
        digest = submit(pool, _obstacles_and_digest, plan.world, path).result
        if pictures:
            submit(pool, _import_drawing)
    write_plan_json(plan, folder / "plan.json", obstacles_sha256=digest)
    for name, writer in (extra or {}).items():
        writer(folder / name)
    names: list[str] = []
    if pictures:
        from orchard.report.pictures import SCENE, write_pictures
        from orchard.report.scene import write_scene_glb
        from orchard.report.wood import WorldWood

        wood = WorldWood(plan.world)
        if pool is None:
            drawn = write_pictures({}, wood, folder, index=_index(folder))
        else:
            from orchard.report.gantt import draw_gantt
            from orchard.report.pictures import GANTT

            later = submit(pool, _drawings, plan.world, folder)
            index = _index(folder)
            scene = write_scene_glb({}, wood, folder / SCENE, index=index)
            gantt = draw_gantt({}, folder / GANTT, index=index)
            drawn = [*later.result(), gantt, scene]
        names = [p.name for p in drawn]
    (folder / "summary.md").write_text(summary_markdown(plan, names), encoding="utf-8")
