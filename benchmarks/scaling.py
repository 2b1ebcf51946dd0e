"""How planning time, memory and makespan grow with the orchard and the fleet.

Two parts, because the per-tree stage (zones, reach, collision-aware moves)
costs seconds per tree on 2 shared cores while the fleet stage is global:

A. Measured end to end: ``plan_world`` on rows of tall-spindle trees (1 m
   apart, rows 3.5 m apart, APPLES apples per tree, default PlanParams, robot
   ur5-lift), per-tree stage in a LocalEngine(2) pool, fleet stage for 1..16
   robots on the same tree plans (tree plans do not depend on the fleet size).
B. Fleet stage at scale (up to 480 trees, > 100,000 apples): the tree plans
   of part A's 8-tree row (those that planned without error) are copied
   (translated, ids renamed) onto every position of larger blocks, tree (i, j)
   being prototype j mod (number of prototypes); the real
   fleet stage (``orchard.plan.fleet_stage.fleet_result`` + ``plan_metrics``)
   then splits the whole block over 1..16 robots. The copied tree plans are not
   re-checked against their new neighbours; part B measures the fleet stage.
   The full-pipeline wall time at that size is *estimated* as the mean per-tree
   time of part A times the number of trees over 2 workers, plus the measured
   fleet stage.

A tree whose planning raises an OrchardError is recorded as failed (its apples
unreachable, see _common.TimedEngine) instead of ending the run.

Growth exponents: least squares of log(time) on log(apples).

Run: python benchmarks/scaling.py [--quick]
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
    TimedEngine,
    load_note,
    machine,
    peak_children_rss_mb,
    peak_rss_mb,
    rows_world,
    say,
    translated_plan,
    translated_tree,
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
from orchard.world import grow_tree, position_seed
from orchard.world.tree import Tree, World

FORM = "tall-spindle"
APPLES = 220
SEED = 11
ROW_M, TREE_M, HEADLAND_M, SLOT_MARGIN_M = 3.5, 1.0, 6.0, 0.03
WORKERS = 2
FLEETS = (1, 2, 4, 8, 16)
PART_A = ((1, 1), (1, 2), (1, 4), (1, 8), (2, 8), (4, 8))  # (rows, trees per row)
PART_B = ((1, 8), (2, 16), (4, 30), (8, 30), (10, 30), (12, 40))
PROTOTYPES = 8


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


def part_a(robot: Robot, layouts: tuple[tuple[int, int], ...]) -> tuple[list, list[TreePlan]]:
    rows_out: list[dict[str, Any]] = []
    prototypes: list[TreePlan] = []
    for rows, per_row in layouts:
        world = block(rows, per_row)
        say(f"A {world.name}: {len(world.trees)} trees, {world.n_apples} apples")
        engine = TimedEngine(LocalEngine(WORKERS), label=lambda t: f"tree {t.tree.id}")
        t0 = time.perf_counter()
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
                "peak_rss_child_mb": peak_children_rss_mb(),
                "fleets": fleets,
            }
        )
        say(f"A {world.name}: {total:.1f} s, makespan(1) {plan.metrics.makespan_s:.0f} s")
        if (rows, per_row) == (1, PROTOTYPES):
            prototypes = [t for t in trees if t.tree not in engine.errors]
    return rows_out, prototypes


def part_b(
    robot: Robot,
    protos: list[TreePlan],
    proto_trees: dict[str, Tree],
    layouts: tuple,
    a_mean: float,
) -> list[dict[str, Any]]:
    out = []
    for rows, per_row in layouts:
        plans, trees = [], []
        for i in range(rows):
            for j in range(per_row):
                proto = protos[j % len(protos)]
                tree = proto_trees[proto.tree]
                d = np.array([j * TREE_M - tree.base_xyz[0], i * ROW_M - tree.base_xyz[1], 0.0])
                new_id = f"t{i * per_row + j}"
                plans.append(translated_plan(proto, new_id, d))
                trees.append(translated_tree(tree, new_id, d, i))
        world = rows_world(f"{rows}x{per_row}", trees, rows, per_row, ROW_M, TREE_M, HEADLAND_M)
        say(f"B {world.name}: {len(trees)} trees, {world.n_apples} apples")
        fleets = []
        for f in FLEETS:
            r = fleet_run(world, robot, plans, f)
            fleets.append(r)
            if "skipped" in r:
                say(f"  {f} robots: skipped ({r['skipped']})")
                continue
            r["estimated_pipeline_wall_s"] = a_mean * len(trees) / WORKERS + r["fleet_stage_s"]
            say(f"  {f} robots: {r['fleet_stage_s']:.2f} s, efficiency {r['efficiency']:.3f}")
        out.append(
            {
                "layout": world.name,
                "trees": len(trees),
                "apples": world.n_apples,
                "zones": fleets[0]["zones"],
                "prototypes": [p.tree for p in protos],
                "fleets": fleets,
            }
        )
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
    for k, f in enumerate(FLEETS):
        pts = [(r["apples"], r["fleets"][k]) for r in b if "skipped" not in r["fleets"][k]]
        if len(pts) >= 2:
            out[f"B_fleet_stage_{f}_robots"] = exponent(
                [a for a, _ in pts], [x["fleet_stage_s"] for _, x in pts]
            )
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
        "parent / of any pool worker (`getrusage`, cumulative over the run, sizes ascending). "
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
        "## B. Fleet stage at scale (copies of part A's 8-tree row)",
        "",
        f"Prototype tree plans: {', '.join(data['B'][0]['prototypes'])} of part A's 1x8 row "
        "(the trees that planned without error), copied onto every position.",
        "Fleet stage = `fleet_result` (split over robots, safety waits, route expansion) + "
        "`plan_metrics`, measured. Est. pipeline = part A's mean per-tree time x trees / "
        f"{WORKERS} workers + the measured fleet stage: an **estimate**, not a run. Peak "
        "memory = this process's maximum resident set so far.",
        "",
        "| orchard | trees | apples | zones | robots | fleet stage | makespan | lower bound "
        "| efficiency | old bound | old efficiency | est. pipeline | peak MB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["B"]:
        for f in r["fleets"]:
            if "skipped" in f:
                continue
            lines.append(
                f"| {r['layout']} | {r['trees']} | {r['apples']:,} | {r['zones']:,} | "
                f"{f['fleet']} | {f['fleet_stage_s']:.2f} s | {f['makespan_s']:,.0f} s | "
                f"{f['makespan_lower_bound_s']:,.0f} s | {f['efficiency']:.3f} | "
                f"{f['old_lower_bound_s']:,.0f} s | {f['old_efficiency']:.3f} | "
                f"{_duration(f['estimated_pipeline_wall_s'])} | {f['peak_rss_mb']:.0f} |"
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
    for f in FLEETS:
        key = f"B_fleet_stage_{f}_robots"
        n = sum("skipped" not in x for r in data["B"] for x in r["fleets"] if x["fleet"] == f)
        if key in e:
            lines.append(
                f"- B, fleet stage with {f} robot{'s' if f > 1 else ''} ({n} sizes): "
                f"e = {e[key]:.2f}"
            )
    lines += [
        "",
        "n/a: `orchard.fleet.headland_depots` starts at most 2 robots per aisle "
        "(2 x (rows + 1)); larger fleets on fewer rows are not run.",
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
    layouts_a = ((1, 1), (1, PROTOTYPES)) if args.quick else PART_A
    layouts_b = PART_B[:3] if args.quick else PART_B
    start = machine()
    t0 = time.perf_counter()
    robot = load_robot("ur5-lift")
    a, protos = part_a(robot, layouts_a)
    proto_world = block(1, PROTOTYPES)
    proto_trees = {t.id: t for t in proto_world.trees}
    mean = float(np.mean([r["per_tree_s_mean"] for r in a if r["trees"] == PROTOTYPES]))
    b = part_b(robot, protos, proto_trees, layouts_b, mean)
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
