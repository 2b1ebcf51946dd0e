"""``orchard plan`` as a library call: load inputs, plan, write the output folder."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from orchard.engine.local import Engine, LocalEngine
from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.output import write_plan
from orchard.plan.pipeline import plan_world
from orchard.plan.results import Plan
from orchard.plan.store import TreeStore
from orchard.report.progress import ProgressPrinter
from orchard.report.summary import summary_text
from orchard.world import load_world, single_tree_world, tree_from_files
from orchard.world.tree import World

TREE_STORE = ".trees"


@dataclass(frozen=True)
class PlanRequest:
    """What ``orchard plan`` was asked to do."""

    world: str | None = None
    apples_csv: str | None = None
    units: str = "m"
    wood_mesh: str | None = None
    robot: str = "ur5-lift"
    params_file: str | None = None
    overrides: dict[str, Any] = field(default_factory=dict)
    out_dir: str | None = None
    workers: int | None = None
    engine: str = "local"
    scheduler: str | None = None
    resume: bool = False
    quiet: bool = False


@dataclass(frozen=True, eq=False)
class PlanResult:
    plan: Plan
    out_dir: Path
    summary: str


def load_inputs(request: PlanRequest) -> tuple[World, Any, PlanParams]:
    """World, robot and parameters; every problem is an InputError naming its file."""
    if request.apples_csv is not None:
        tree = tree_from_files(
            "t0", apples_csv=request.apples_csv, wood_mesh=request.wood_mesh, units=request.units
        )
        world = single_tree_world(Path(request.apples_csv).stem, tree)
    else:
        world = load_world(str(request.world))
    robot = load_robot(request.robot)
    params = PlanParams.from_toml(request.params_file) if request.params_file else PlanParams()
    params = params.with_overrides(**request.overrides)
    return world, robot, params


def _engine(request: PlanRequest) -> Engine:
    if request.engine == "dask":
        from orchard.engine.dask_engine import DaskEngine

        return DaskEngine(request.scheduler, workers=request.workers)
    return LocalEngine(request.workers)


def run_plan(request: PlanRequest) -> PlanResult:
    """Plan and write ``out_dir`` (default ``out/<world name>``); nothing is written on error."""
    world, robot, params = load_inputs(request)
    out_dir = Path(request.out_dir) if request.out_dir else Path("out") / world.name
    progress = ProgressPrinter("trees planned", quiet=request.quiet)
    store = TreeStore(out_dir / TREE_STORE)
    if not request.resume:
        store.clear()
    plan = plan_world(world, robot, params, engine=_engine(request), progress=progress, store=store)
    if store.loaded:
        progress.note(f"resumed {store.loaded} tree(s) from {store.folder}")
    write_plan(plan, out_dir, keep=(TREE_STORE,))
    return PlanResult(plan, out_dir, summary_text(plan))
