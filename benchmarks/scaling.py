"""How planning time, memory and makespan grow with the orchard and the fleet.

Two parts, both planning every tree for real:

A. Measured end to end: ``plan_world`` on rows of tall-spindle trees (1 m
   apart, rows 3.5 m apart, APPLES apples per tree, default PlanParams, robot
   ur5-lift), per-tree stage in a LocalEngine(2) pool, fleet stage for 1..16
   robots on the same tree plans (tree plans do not depend on the fleet size).
B. Real planning at every size up to the farm: blocks of benchmarks/farm.py's
   farm (tall-spindle, seed 11, rows 3.5 m apart, trees 1 m apart; a tree
   depends only on its position, so each block is the corner of the next),
   sizes geometric from 8 to 720 trees (x3 a step), every tree planned by
   ``plan_world`` in a LocalEngine(2) pool, 16 robots (fewer where the block has
   no room for them). Wall time, CPU (this process + its workers), the per-tree
   stage's end, the parent's and the largest worker's peak resident memory
   (sampled from /proc during the run), and the growth exponents of wall time,
   CPU and memory in apples.

A tree whose planning raises an OrchardError is recorded as failed (its apples
unreachable, see _common.TimedEngine) instead of ending the run.

Growth exponents: least squares of log(time) (or log(memory)) on log(apples).

Run: python benchmarks/scaling.py [--quick]   (--quick: part B up to 72 trees)
Writes benchmarks/results/scaling.md and scaling.json.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from typing import Any

import numpy as np
from _common import (
    MemorySampler,
    TimedEngine,
    load_note,
    machine,
    peak_rss_mb,
    rows_world,
    say,
    write_results,
)

from orchard.engine import LocalEngine
from orchard.errors import InputError
from orchard.fleet import load_robot
from orchard.fleet.layout import AisleLayout, fleet_capacity
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.fleet_stage import fleet_result
from orchard.plan.metrics import plan_metrics
from orchard.plan.pipeline import plan_world
from orchard.plan.results import TreePlan
from orchard.world import grow_tree, position_seed, tile_orchard
from orchard.world.tree import Tree, World

FORM = "tall-spindle"
APPLES = 220
SEED = 11
ROW_M, TREE_M, HEADLAND_M, SLOT_MARGIN_M = 3.5, 1.0, 6.0, 0.03
WORKERS = 2
FLEETS = (1, 2, 4, 8, 16)
PART_A = ((1, 1), (1, 2), (1, 4), (1, 8), (2, 8), (4, 8))  # (rows, trees per row)
PART_B = ((1, 8), (2, 12), (4, 18), (8, 27), (16, 45))  # 8, 24, 72, 216, 720 trees
PART_B_QUICK = PART_B[:3]
FARM_FLEET = 16


def grow(i: int, j: int, tree_id: str) -> Tree:
    """The tree at (row i, position j): tile_orchard's seeds and slot, APPLES apples
    (fewer, 20 at a time, where the tree has no room for them)."""
    n = APPLES
    while True:
        try:
            tree = grow_tree(
                FORM,
                seed=position_seed(SEED, i, j),
                tree_id=tree_id,
                base_xyz=(j * TREE_M, i * ROW_M, 0.0),
                half_width_x_m=TREE_M / 2.0 - SLOT_MARGIN_M,
                n_apples=n,
            )
            return replace(tree, row=i)
        except InputError:
            n -= 20


def block(rows: int, per_row: int) -> World:
    trees = [grow(i, j, f"t{i * per_row + j}") for i in range(rows) for j in range(per_row)]
    return rows_world(f"{rows}x{per_row}", trees, rows, per_row, ROW_M, TREE_M, HEADLAND_M)


def fleet_run(world: World, robot: Robot, trees: list[TreePlan], fleet: int) -> dict[str, Any]:
    """The fleet stage for ``fleet`` robots; skipped (``makespan_s`` None) when the block has
    no room for them (orchard.fleet.layout.fleet_capacity). Efficiency with the certified
    bound (safety rules included) and with the old bound (without them)."""
    room = fleet_capacity(AisleLayout.from_world(world), robot.safety_distance_m)
    if fleet > room:
        return {"fleet": fleet, "skipped": f"room for {room} < {fleet} robots"}
    params = PlanParams(fleet=fleet)
    t0 = time.perf_counter()
    result = fleet_result(world, robot, params, trees)
    m = plan_metrics(trees, result.routes, result.bound.value_s)
    return {
        "fleet": fleet,
        "fleet_stage_s": time.perf_counter() - t0,
        "makespan_s": m.makespan_s,
        "makespan_lower_bound_s": m.makespan_lower_bound_s,
        "efficiency": m.efficiency,
        "old_lower_bound_s": result.bound.old_s,
        "old_efficiency": result.bound.old_s / m.makespan_s if m.makespan_s > 0 else 1.0,
        "zones": m.zones,
        "wait_s": m.wait_s,
        "peak_rss_mb": peak_rss_mb(),
    }


def part_a(robot: Robot, layouts: tuple[tuple[int, int], ...]) -> list[dict[str, Any]]:
    rows_out: list[dict[str, Any]] = []
    for rows, per_row in layouts:
        world = block(rows, per_row)
        say(f"A {world.name}: {len(world.trees)} trees, {world.n_apples} apples")
        engine = TimedEngine(LocalEngine(WORKERS), label=lambda t: f"tree {t.tree.id}")
        t0 = time.perf_counter()
        with MemorySampler() as mem:
            plan = plan_world(world, robot, PlanParams(fleet=1), engine=engine)
        total = time.perf_counter() - t0
        per_tree = np.array(list(engine.seconds.values()))
        tasks_ok = [i for i, t in enumerate(world.trees) if t.id not in engine.errors]
        ok_s = float(sum(engine.seconds[i] for i in tasks_ok))
        ok_apples = int(sum(world.trees[i].n_apples for i in tasks_ok))
        trees = list(plan.trees)
        fleets = [fleet_run(world, robot, trees, f) for f in FLEETS]
        tree_stage = total - fleets[0]["fleet_stage_s"]
        rows_out.append(
            {
                "layout": world.name,
                "trees": len(world.trees),
                "apples": world.n_apples,
                "wall_s": total,
                "tree_stage_wall_s": tree_stage,
                "per_tree_s_mean": float(per_tree.mean()),
                "per_tree_s_max": float(per_tree.max()),
                "per_tree_s_sum": float(per_tree.sum()),
                "planned_trees_s_sum": ok_s,
                "planned_trees_apples": ok_apples,
                "unreachable": plan.metrics.unreachable,
                "failed_trees": engine.errors,
                "peak_rss_parent_mb": peak_rss_mb(),
                "peak_rss_child_mb": mem.worker_mb,
                "fleets": fleets,
            }
        )
        say(f"A {world.name}: {total:.1f} s, makespan(1) {plan.metrics.makespan_s:.0f} s")
    return rows_out


def farm_block(rows: int, per_row: int) -> World:
    """The first ``rows`` x ``per_row`` positions of benchmarks/farm.py's farm."""
    return tile_orchard(
        f"farm[{rows}x{per_row}]",
        rows=rows,
        trees_per_row=per_row,
        row_spacing_m=ROW_M,
        tree_spacing_m=TREE_M,
        form=FORM,
        seed=SEED,
        headland_m=HEADLAND_M,
    )


def real_run(world: World, robot: Robot, fleet: int) -> dict[str, Any]:
    """``plan_world`` of ``world`` for ``fleet`` robots in a pool: times, CPU, memory."""
    start = time.perf_counter()
    trees_done = [0.0]

    def progress(done: int, total: int, *_: Any) -> None:
        if done == total:
            trees_done[0] = time.perf_counter() - start

    with MemorySampler() as mem:
        base_mb = mem.parent_mb
        engine = LocalEngine(WORKERS)
        plan = plan_world(world, robot, PlanParams(fleet=fleet), engine=engine, progress=progress)
    wall = time.perf_counter() - start
    cpu = mem.cpu_s
    m = plan.metrics
    return {
        "layout": world.name,
        "trees": len(world.trees),
        "apples": world.n_apples,
        "robots": fleet,
        "wall_s": wall,
        "tree_stage_s": trees_done[0],
        "after_trees_s": wall - trees_done[0],
        "cpu_s": cpu,
        "cores_used": cpu / wall if wall > 0 else 0.0,
        "parent_start_mb": base_mb,
        "parent_peak_mb": mem.parent_mb,
        "worker_peak_mb": mem.worker_mb,
        "zones": m.zones,
        "unreachable": m.unreachable,
        "makespan_s": m.makespan_s,
        "efficiency": m.efficiency,
    }


def part_b(robot: Robot, layouts: tuple[tuple[int, int], ...]) -> list[dict[str, Any]]:
    """Every tree of every block planned (see the module docstring)."""
    out = []
    for rows, per_row in layouts:
        world = farm_block(rows, per_row)
        room = fleet_capacity(AisleLayout.from_world(world), robot.safety_distance_m)
        fleet = min(FARM_FLEET, room)
        say(f"B {world.name}: {len(world.trees)} trees, {world.n_apples} apples, {fleet} robots")
        r = real_run(world, robot, fleet)
        say(
            f"B {world.name}: {r['wall_s']:.1f} s (trees {r['tree_stage_s']:.1f} s), "
            f"CPU {r['cpu_s']:.1f} s, parent {r['parent_peak_mb']:.0f} MB, "
            f"worker {r['worker_peak_mb']:.0f} MB"
        )
        out.append(r)
    return out


def exponent(apples: list[float], seconds: list[float]) -> float:
    """Slope of log(seconds) on log(apples) (least squares)."""
    return float(np.polyfit(np.log(apples), np.log(seconds), 1)[0])


def exponents(a: list[dict], b: list[dict]) -> dict[str, float]:
    out = {
        "A_pipeline_wall_fleet1": exponent([r["apples"] for r in a], [r["wall_s"] for r in a]),
        "A_tree_stage_cpu": exponent([r["apples"] for r in a], [r["per_tree_s_sum"] for r in a]),
    }
    ok = [r for r in a if r["planned_trees_apples"] > 0]
    if len(ok) >= 2:
        out["A_tree_stage_planned_trees"] = exponent(
            [r["planned_trees_apples"] for r in ok], [r["planned_trees_s_sum"] for r in ok]
        )
    if len(b) >= 2:
        apples = [r["apples"] for r in b]
        out["B_wall"] = exponent(apples, [r["wall_s"] for r in b])
        out["B_cpu"] = exponent(apples, [r["cpu_s"] for r in b])
        out["B_tree_stage"] = exponent(apples, [r["tree_stage_s"] for r in b])
        out["B_parent_peak_mb"] = exponent(apples, [r["parent_peak_mb"] for r in b])
        out["B_parent_growth_mb"] = exponent(
            apples, [max(r["parent_peak_mb"] - r["parent_start_mb"], 1.0) for r in b]
        )
        out["B_worker_peak_mb"] = exponent(apples, [r["worker_peak_mb"] for r in b])
    return out


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def markdown(data: dict[str, Any]) -> str:
    fl = " | ".join(f"{f} robot{'s' if f > 1 else ''}" for f in FLEETS)
    lines = [
        "# Scaling: trees, apples, robots",
        "",
        f"Command: `{data['command']}` (total {data['total_s']:.0f} s). Tall-spindle trees "
        f"({APPLES} apples each, fewer where a tree has no room), 1 m apart, rows 3.5 m apart, "
        "robot `ur5-lift`, default PlanParams (cover zoning, beta 1.7 m, OMPL budget "
        f"{data['ompl_budget_checks']} checks, not reduced).",
        "",
        f"## A. Full pipeline, measured (`plan_world`, per-tree stage in LocalEngine({WORKERS}))",
        "",
        "Wall = whole `plan_world` with 1 robot; per tree = one tree's stage as timed inside "
        "its worker (2 workers share 2 loaded cores); peak memory = max resident set of the "
        "parent (`getrusage`, cumulative over the run, sizes ascending) / of the largest pool "
        "worker during this size's run (sampled from /proc every 50 ms). "
        "Makespan (efficiency = certified lower bound / makespan, then the same with the old "
        "bound, which ignores the safety rules: docs/fleet.md) from the fleet stage run again "
        "on the same tree plans for each fleet size.",
        "",
        f"| orchard | trees | apples | failed trees | wall | per tree mean / max "
        f"| parent / worker MB | {fl} |",
        "|---|---|---|---|---|---|---|" + "---|" * len(FLEETS),
    ]
    for r in data["A"]:
        cells = " | ".join(
            "n/a"
            if "skipped" in f
            else f"{f['makespan_s']:.0f} s ({f['efficiency']:.2f} / old {f['old_efficiency']:.2f})"
            for f in r["fleets"]
        )
        lines.append(
            f"| {r['layout']} | {r['trees']} | {r['apples']:,} | {len(r['failed_trees'])} | "
            f"{r['wall_s']:.1f} s | "
            f"{r['per_tree_s_mean']:.1f} / {r['per_tree_s_max']:.1f} s | "
            f"{r['peak_rss_parent_mb']:.0f} / {r['peak_rss_child_mb']:.0f} | {cells} |"
        )
    lines += [
        "",
        f"## B. Real planning at every size up to the farm (LocalEngine({WORKERS}))",
        "",
        "Blocks of benchmarks/farm.py's farm (each the corner of the next), every tree "
        f"planned; {FARM_FLEET} robots where the block has room for them. Wall = whole "
        "`plan_world`; trees = when the last tree arrived; after = fleet stage and metrics; "
        "CPU = this process + its pool workers; parent = this process's peak resident "
        "memory during the run (at its start in brackets), worker = the largest pool "
        "worker's (both sampled from /proc every 50 ms).",
        "",
        "| orchard | trees | apples | robots | wall | trees | after | CPU | cores used "
        "| parent MB (start) | worker MB | zones | unreachable | efficiency |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["B"]:
        lines.append(
            f"| {r['layout']} | {r['trees']} | {r['apples']:,} | {r['robots']} | "
            f"{_duration(r['wall_s'])} | {r['tree_stage_s']:.1f} s | {r['after_trees_s']:.1f} s "
            f"| {r['cpu_s']:.0f} s | {r['cores_used']:.2f} | {r['parent_peak_mb']:.0f} "
            f"({r['parent_start_mb']:.0f}) | {r['worker_peak_mb']:.0f} | {r['zones']:,} | "
            f"{r['unreachable']} | {r['efficiency']:.3f} |"
        )
    e = data["exponents"]
    lines += [
        "",
        "## Growth exponents (time ~ apples^e, log-log least squares)",
        "",
        f"- A, full pipeline wall, 1 robot ({len(data['A'])} sizes): "
        f"e = {e['A_pipeline_wall_fleet1']:.2f}",
        f"- A, per-tree stage, summed over trees: e = {e['A_tree_stage_cpu']:.2f}",
    ]
    if "A_tree_stage_planned_trees" in e:
        lines.append(
            "- A, per-tree stage summed over the trees that planned without error, against "
            f"their apples: e = {e['A_tree_stage_planned_trees']:.2f}"
        )
    if "B_wall" in e:
        n = len(data["B"])
        lines += [
            f"- B, wall time in apples ({n} sizes, target at most 1.05): e = {e['B_wall']:.2f}",
            f"- B, CPU: e = {e['B_cpu']:.2f}; per-tree stage's wall: e = {e['B_tree_stage']:.2f}",
            f"- B, parent peak memory: e = {e['B_parent_peak_mb']:.2f}; its growth over the "
            f"start of each run: e = {e['B_parent_growth_mb']:.2f}",
            f"- B, largest worker's peak memory: e = {e['B_worker_peak_mb']:.2f}",
        ]
    lines += [
        "",
        "n/a: the block has no room for that many robots "
        "(`orchard.fleet.layout.fleet_capacity`: per aisle as many as stand along it at the "
        "safety distance, and at least its two headland ends).",
    ]
    lines += ["", "Trees whose planning failed in part A (apples counted unreachable):", ""]
    lines += [
        f"- {r['layout']} {tree}: {err}"
        for r in data["A"]
        for tree, err in r["failed_trees"].items()
    ] or ["- none"]
    lines += ["", "- " + data["load_note"], ""]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--quick", action="store_true", help="fewer and smaller orchards")
    args = ap.parse_args()
    layouts_a = ((1, 1), (1, 8)) if args.quick else PART_A
    layouts_b = PART_B_QUICK if args.quick else PART_B
    start = machine()
    t0 = time.perf_counter()
    robot = load_robot("ur5-lift")
    a = part_a(robot, layouts_a)
    b = part_b(robot, layouts_b)
    end = machine()
    data = {
        "benchmark": "scaling",
        "command": "python benchmarks/scaling.py" + (" --quick" if args.quick else ""),
        "form": FORM,
        "apples_per_tree": APPLES,
        "seed": SEED,
        "workers": WORKERS,
        "ompl_budget_checks": PlanParams().ompl_budget_checks,
        "A": a,
        "B": b,
        "exponents": exponents(a, b),
        "machine_start": start,
        "machine_end": end,
        "load_note": load_note(start, end),
        "total_s": time.perf_counter() - t0,
    }
    write_results("scaling", data, markdown(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
