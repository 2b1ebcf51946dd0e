"""A whole farm block, end to end: more than 100,000 apples planned, written and validated.

Unlike scaling.py's part B (fleet stage on copied tree plans), this plans every
tree for real: tile_orchard -> plan_world (local pool) -> write_plan -> validate_plan.
Writes benchmarks/results/farm.md and farm.json.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from _common import load_note, machine, peak_children_rss_mb, peak_rss_mb, say, write_results

from orchard import load_robot, plan_world, validate_plan, write_plan
from orchard.engine import LocalEngine
from orchard.params import PlanParams
from orchard.world import tile_orchard


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--rows", type=int, default=16)
    ap.add_argument("--trees-per-row", type=int, default=45)
    ap.add_argument("--fleet", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    start = machine()
    world = tile_orchard(
        "farm",
        rows=args.rows,
        trees_per_row=args.trees_per_row,
        row_spacing_m=3.5,
        tree_spacing_m=1.0,
        form="tall-spindle",
        seed=11,
        headland_m=6.0,
    )
    robot = load_robot("ur5-lift")
    say(f"{len(world.trees)} trees, {world.n_apples} apples, {args.fleet} robots")
    t0 = time.perf_counter()
    done = [0]

    def progress(k: int, total: int, counters: dict[str, int]) -> None:
        if k - done[0] >= 50 or k == total:
            done[0] = k
            say(f"  {k}/{total} trees, {time.perf_counter() - t0:.0f} s")

    plan = plan_world(
        world,
        robot,
        PlanParams(fleet=args.fleet, seed=0),
        engine=LocalEngine(args.workers),
        progress=progress,
    )
    t_plan = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "farm"
        t1 = time.perf_counter()
        write_plan(plan, out)
        t_write = time.perf_counter() - t1
        t2 = time.perf_counter()
        findings = validate_plan(out)
        t_validate = time.perf_counter() - t2
        plan_mb = (out / "plan.json").stat().st_size / 1e6
    m = plan.metrics
    data = {
        "trees": len(world.trees),
        "apples": world.n_apples,
        "robots": args.fleet,
        "workers": args.workers,
        "plan_s": round(t_plan, 1),
        "write_s": round(t_write, 1),
        "validate_s": round(t_validate, 1),
        "plan_json_mb": round(plan_mb, 1),
        "peak_parent_mb": round(peak_rss_mb()),
        "peak_worker_mb": round(peak_children_rss_mb()),
        "zones": m.zones,
        "zones_lower_bound": m.zones_lower_bound,
        "unreachable": m.unreachable,
        "ompl_calls": m.ompl_calls,
        "makespan_s": round(m.makespan_s, 1),
        "makespan_lower_bound_s": round(m.makespan_lower_bound_s, 1),
        "efficiency": round(m.efficiency, 3),
        "validator_findings": len(findings),
        "machine": start,
    }
    end = machine()
    md = "\n".join(
        [
            "# A whole farm block, end to end",
            "",
            f"Command: `python benchmarks/farm.py --rows {args.rows} "
            f"--trees-per-row {args.trees_per_row} --fleet {args.fleet} "
            f"--workers {args.workers}`. Tall-spindle rows 3.5 m apart, trees 1 m apart, "
            "robot `ur5-lift`, default parameters. Every tree planned (no copies).",
            "",
            "| trees | apples | robots | plan | write | validate | plan.json | peak MB "
            "(parent / worker) | zones (bound) | unreachable | OMPL calls | makespan | "
            "lower bound | efficiency | findings |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
            f"| {data['trees']} | {data['apples']:,} | {args.fleet} | {t_plan / 60:.1f} min | "
            f"{t_write:.0f} s | {t_validate:.0f} s | {plan_mb:.0f} MB | "
            f"{data['peak_parent_mb']} / {data['peak_worker_mb']} | {m.zones:,} "
            f"({m.zones_lower_bound:,}) | {m.unreachable} | {m.ompl_calls:,} | "
            f"{m.makespan_s:,.0f} s | {m.makespan_lower_bound_s:,.0f} s | {m.efficiency:.3f} | "
            f"{len(findings)} |",
            "",
            f"- {load_note(start, end)}",
            "",
        ]
    )
    write_results("farm", data, md)
    say(md)
    return 0 if not findings else 1


if __name__ == "__main__":
    raise SystemExit(main())
