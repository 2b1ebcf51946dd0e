"""``orchard plan`` as a library call: load inputs, plan, write the output folder."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from orchard.catalog import resolve
from orchard.engine.local import Engine, LocalEngine
from orchard.errors import InputError
from orchard.fleet import load_robot
from orchard.fleet.layout import AisleLayout, fleet_capacity
from orchard.fleet.robot import Robot
from orchard.output import write_plan
from orchard.output.folder import check_out_dir, claim_out_dir
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.results import Plan
from orchard.plan.store import TreeStore
from orchard.plan.tasks import check_approach, check_base_fits, zone_diameter_m
from orchard.report.progress import ProgressPrinter
from orchard.report.summary import summary_text
from orchard.world import load_world, single_tree_world, tree_from_files
from orchard.world.given import given_tree_world
from orchard.world.terrain import load_ground_csv, with_ground
from orchard.world.tree import World

TREE_STORE = ".trees"


@dataclass(frozen=True)
class PlanRequest:
    """What ``orchard plan`` was asked to do."""

    world: str | None = None
    apples_csv: str | None = None
    units: str | None = None  # length unit of apples_csv (None: metres)
    ground_z: float | None = None  # the ground's z in apples_csv and wood_mesh (units)
    ground: str | None = None  # ground mode for apples_csv (None: auto; terrain.MODES)
    ground_csv: str | None = None  # surveyed ground points for apples_csv (units)
    wood_mesh: str | None = None
    wood_up: str | None = None  # wood_mesh's up axis (None: z)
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
            "t0",
            apples_csv=request.apples_csv,
            wood_mesh=request.wood_mesh,
            units=request.units or "m",
            ground_z=request.ground_z or 0.0,
            wood_up=request.wood_up or "z",
        )
        name = Path(request.apples_csv).stem
        world = given_tree_world(name, tree, source=str(request.apples_csv)) or single_tree_world(
            name, tree
        )
        points = (
            load_ground_csv(request.ground_csv, request.units or "m", request.ground_z or 0.0)
            if request.ground_csv is not None
            else None
        )
        world = with_ground(
            world, request.ground or "auto", points, request.ground_csv or request.apples_csv
        )
    else:
        world = load_world(str(request.world))
    robot = load_robot(request.robot)
    params = PlanParams.from_toml(request.params_file) if request.params_file else PlanParams()
    params = params.with_overrides(**request.overrides)
    try:
        check_approach(params, robot)
    except InputError as exc:  # the params file when it set the allowance, else the robot's
        changed = params.stem_allowance_m != PlanParams().stem_allowance_m
        culprit = request.params_file if changed else resolve("robots", request.robot)
        raise InputError(exc.problem, culprit) from None
    try:
        check_base_fits(world, robot)
    except InputError as exc:
        raise InputError(exc.problem, resolve("robots", request.robot)) from None
    try:
        zone_diameter_m(params, robot)
    except InputError as exc:  # --beta on the command line, else the params file's beta_m
        if request.overrides.get("beta_m") is not None:
            raise InputError(exc.problem.replace("beta_m", "--beta", 1)) from None
        raise InputError(exc.problem, request.params_file) from None
    return world, robot, params


def check_request(request: PlanRequest) -> None:
    """Option values and combinations, before any file is read."""
    if (request.world is None) == (request.apples_csv is None):
        raise InputError("give either a WORLD or --apples FILE.csv (not both, not neither)")
    if request.world is not None:
        for option, value in (
            ("--wood", request.wood_mesh),
            ("--units", request.units),
            ("--ground-z", request.ground_z),
            ("--ground", request.ground),
            ("--ground-csv", request.ground_csv),
        ):
            if value is not None:
                raise InputError(
                    f"{option} {value!r} applies to --apples only; a WORLD file names its own "
                    "meshes and units"
                )
    workers = request.workers
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise InputError(f"--workers must be a positive integer, got {workers!r}")
    if request.engine not in ("local", "dask"):
        raise InputError(f"--engine must be local or dask, got {request.engine!r}")
    if request.scheduler is not None and request.engine != "dask":
        raise InputError(f"--scheduler {request.scheduler!r} needs --engine dask")


def check_fleet(
    world: World, fleet: int, robot: Robot | None = None, params_file: str | None = None
) -> None:
    """A row world has room for as many robots as stand along its aisles at the
    safety distance (:func:`orchard.fleet.layout.fleet_capacity`). ``params_file``:
    the file the fleet size came from (None: ``--fleet``)."""
    if not world.rows:
        return
    distance = robot.safety_distance_m if robot is not None else 2.0
    room = fleet_capacity(AisleLayout.from_world(world), distance)
    if fleet > room:
        raise InputError(
            f"{'fleet' if params_file else '--fleet'} must be at most {room} for world "
            f"{world.name!r} ({len(world.rows)} rows: robots per aisle at the safety "
            f"distance {distance:g} m), got {fleet}",
            params_file,
        )


def _engine(request: PlanRequest) -> Engine:
    if request.engine == "dask":
        from orchard.engine.dask_engine import DaskEngine

        return DaskEngine(request.scheduler, workers=request.workers)
    return LocalEngine(request.workers)


def run_plan(request: PlanRequest) -> PlanResult:
    """Plan and write ``out_dir`` (default ``out/<world name>``).

    Every input and the output folder are checked before planning starts. On
    error nothing is left behind (no ``.trees/``, no folder this run made); an
    interrupt keeps ``.trees/`` so that ``--resume`` can go on from it.
    """
    check_request(request)
    world, robot, params = load_inputs(request)
    from_file = request.params_file if request.overrides.get("fleet") is None else None
    check_fleet(world, params.fleet, robot, from_file)
    shown = Path(request.out_dir) if request.out_dir else Path("out") / world.name
    out_dir = check_out_dir(shown)
    engine = _engine(request)
    progress = ProgressPrinter("trees planned", quiet=request.quiet)
    claim = claim_out_dir(out_dir)
    store = TreeStore(out_dir / TREE_STORE)
    if not request.resume:
        store.clear()
    kept_store = store.folder.exists()
    try:
        plan = plan_world(world, robot, params, engine=engine, progress=progress, store=store)
        if store.loaded:
            progress.note(f"resumed {store.loaded} tree(s) from {shown / TREE_STORE}")
        write_plan(plan, out_dir, keep=(TREE_STORE,))
    except KeyboardInterrupt:
        claim.release(keep=(TREE_STORE,))  # keeps the folder when .trees/ holds work
        raise
    except BaseException:
        if not kept_store:
            store.clear()
        claim.release(keep=(TREE_STORE,))
        raise
    return PlanResult(plan, shown, summary_text(plan))
