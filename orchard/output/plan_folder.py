"""Write a plan's output folder: plan.json, the obstacle mesh, the summary, the pictures.

A large world's folder is written by this process and one helper process side by side
(both cores of a laptop): the helper writes the obstacle file and its digest while this
process writes ``plan.json`` (the digest is its last field), then draws the PNGs while
this process writes the 3D scene. The files are the same bytes either way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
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
    from orchard.plan_reader import read_plan
    from orchard.report.draw_data import index_plan

    # The dict lives only while indexing; its structure is the writer's own, not re-checked.
    return index_plan(read_plan(folder), check=False)


def draw_pictures(plan: Plan, folder: Path) -> list[Path]:
    """The pictures of ``plan``, drawn from the plan file just written in ``folder`` (as
    ``orchard show`` reads it) and from the world's wood tree by tree (never the whole
    obstacle mesh). matplotlib is imported here, only when pictures are drawn."""
    from orchard.report.pictures import write_pictures
    from orchard.report.wood import WorldWood

    return write_pictures({}, WorldWood(plan.world), folder, index=_index(folder))


def _obstacles_and_digest(world: World, path: Path) -> str:
    """The helper's first job: the obstacle file, and its sha256."""
    write_obstacles(world, path)
    return file_sha256(path)


def _import_drawing() -> None:
    """The helper's job while this process still writes plan.json: import matplotlib and
    the pictures' modules (about 0.6 s), so that the drawing starts at once."""
    import orchard.report.pictures  # noqa: F401


def _drawings(world: World, folder: Path) -> list[Path]:
    """The helper's second job: the PNGs, from the plan file just written."""
    from orchard.report.pictures import write_drawings
    from orchard.report.wood import WorldWood

    return write_drawings({}, WorldWood(world), folder, index=_index(folder))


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
    recording the obstacle file's sha256 (``obstacles_sha256``); the pictures are drawn
    by :func:`draw_pictures`. ``extra`` maps more file names to writers (called with the
    path). A world of :data:`HELPER_MIN_TREES` trees or more is written beside a helper
    process (see the module docstring)."""
    if len(plan.world.trees) >= HELPER_MIN_TREES:
        return write_output(
            out_dir,
            {},
            keep=keep,
            then=lambda folder: _write_beside_helper(plan, folder, pictures, extra),
        )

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


def _write_beside_helper(
    plan: Plan,
    folder: Path,
    pictures: bool,
    extra: Mapping[str, Callable[[Path], object]] | None,
) -> None:
    """:func:`write_plan`'s files in ``folder``, with a helper process; the helper is
    ended before an error leaves (so nothing writes into the folder after it)."""
    from orchard.engine.local import helper_pool, stop_pool, submit

    pool = helper_pool(__name__)
    try:
        digest = submit(pool, _obstacles_and_digest, plan.world, folder / OBSTACLES_FILE)
        if pictures:
            submit(pool, _import_drawing)
        write_plan_json(plan, folder / "plan.json", obstacles_sha256=digest.result)
        for name, writer in (extra or {}).items():
            writer(folder / name)
        names: list[str] = []
        if pictures:
            from orchard.report.pictures import SCENE
            from orchard.report.scene import write_scene_glb
            from orchard.report.wood import WorldWood

            drawn = submit(pool, _drawings, plan.world, folder)
            scene = write_scene_glb({}, WorldWood(plan.world), folder / SCENE, index=_index(folder))
            names = [p.name for p in drawn.result()] + [scene.name]
        (folder / "summary.md").write_text(summary_markdown(plan, names), encoding="utf-8")
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)
