"""The one flow: world + robot -> per-tree plans -> fleet routes -> a Plan."""

from __future__ import annotations

from orchard.engine.local import Engine, LocalEngine, Progress
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.fleet_stage import fleet_routes
from orchard.plan.metrics import plan_metrics
from orchard.plan.results import Plan, TreePlan, TreeStats
from orchard.plan.store import TreeStore
from orchard.plan.tasks import run_task, tree_tasks, zone_diameter_m
from orchard.plan.world_frame import in_world_frame
from orchard.world.tree import World


def _counters(stats: TreeStats) -> dict[str, int]:
    return {"moves checked": stats.straight_checks, "OMPL calls": stats.ompl_calls}


def plan_trees(
    world: World,
    robot: Robot,
    params: PlanParams,
    *,
    engine: Engine | None = None,
    progress: Progress | None = None,
    store: TreeStore | None = None,
) -> list[TreePlan]:
    """HOPP stages per tree (zones, free centres, reach, tours, collision-aware moves).

    With a ``store``, finished trees are kept as they arrive and trees already in
    it are not planned again (``--resume``).
    """
    tasks = tree_tasks(world, robot, params)
    results: list[TreePlan | None] = [None] * len(tasks)
    todo = []
    for i, task in enumerate(tasks):
        cached = store.load(task) if store else None
        if cached is None:
            todo.append(i)
        else:
            results[i] = cached
    done = len(tasks) - len(todo)
    stats = sum((r.stats for r in results if r is not None), TreeStats())
    if progress:
        progress(done, len(tasks), _counters(stats))
    for k, plan in (engine or LocalEngine(1))(run_task, [tasks[i] for i in todo]):
        i = todo[k]
        results[i] = plan
        if store:
            store.save(tasks[i], plan)
        done += 1
        stats = stats + plan.stats
        if progress:
            progress(done, len(tasks), _counters(stats))
    return [r for r in results if r is not None]


def plan_world(
    world: World,
    robot: Robot,
    params: PlanParams | None = None,
    *,
    engine: Engine | None = None,
    progress: Progress | None = None,
    store: TreeStore | None = None,
) -> Plan:
    """Plan the harvest of ``world`` by ``params.fleet`` robots of model ``robot``.

    A world whose rows do not run along x is planned in its row frame and the plan
    turned back into the world's coordinates (:mod:`orchard.plan.world_frame`)."""
    params = params or PlanParams()
    beta_m = zone_diameter_m(params, robot)
    trees = plan_trees(world, robot, params, engine=engine, progress=progress, store=store)
    routes, lower_bound_s = fleet_routes(world, robot, params, trees)
    metrics = plan_metrics(trees, routes, lower_bound_s)
    return in_world_frame(Plan(world, robot, params, beta_m, tuple(trees), routes, metrics))
