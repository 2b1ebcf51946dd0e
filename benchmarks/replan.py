"""Replanning from the field on tall-spindle-block with 8 robots.

The plan is executed by ``orchard.field.simulate`` with 10 % pick failures and one
retry, 2 % found apples and robot r3 down for good at 2 h; at 2 h the rest is
planned again. Compared, by makespan (seconds since the plan's start):

(a) no replanning: every robot that still works finishes its own route, then goes
    back to its failed apples (each: the step's move again, the arm to the apple
    and back, one pick, assumed to succeed); r3's remaining apples and the found
    apples are left undone (counted);
(b) ``orchard replan`` at 2 h (default ``--rezone quick``; also ``--rezone changed``);
(c) the remaining apples planned from scratch (``--rezone all``: every tree with
    apples left through the tree stage, robots where they stand),

with the lower bound of the continuation and the replan time: the ``orchard
replan`` command in a fresh process (wall and CPU time, imports included, no
pictures), and the library call in this process (CPU time). Writes
benchmarks/results/replan.md, replan.json and replan_gantt.png (the continuation's
Gantt chart, the parent's schedule up to 2 h greyed out).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from _common import RESULTS, load_note, machine, say, write_results

from orchard import load_robot, load_world, plan_world, write_plan
from orchard.engine import LocalEngine
from orchard.field.events import events_text
from orchard.field.replan import continuation
from orchard.field.simulate import Breakdown, FieldModel, simulate_plan
from orchard.params import PlanParams
from orchard.plan_reader import read_plan
from orchard.report.gantt import draw_gantt
from orchard.validate import check_plan_folder

AT_S = 7200.0
DOWN = "r3"


def no_replanning(plan: dict[str, Any], events: list[Any]) -> dict[str, Any]:
    """(a): each working robot's own route to its end, then its failed apples again."""
    picked = {e.apple for e in events if e.event in ("picked", "missing")}
    failed = {e.apple for e in events if e.event == "failed"} - picked
    found = {e.apple for e in events if e.event == "found"}
    xyz = {a["id"]: np.asarray(a["xyz"], dtype=float) for a in plan["apples"]}
    centers = {z["id"]: np.asarray(z["center"], dtype=float) for z in plan["zones"]}
    finish, undone_down = {}, 0
    for robot in plan["robots"]:
        rid = robot["id"]
        mine = [a for s in robot["route"] for a in s["picks"]]
        if rid == DOWN:
            undone_down = sum(1 for a in mine if a not in picked)
            continue
        end = max((e.t_s for e in events if e.robot == rid), default=0.0)
        extra = 0.0
        for step in robot["route"]:
            left = [a for a in step["picks"] if a in failed]
            if left:
                c = centers[step["zone"]]
                extra += float(step["move"]["time_s"])
                extra += sum(
                    2 * float(np.linalg.norm(xyz[a] - c)) / float(robot["arm_speed_m_s"])
                    + float(robot["pick_s"])
                    for a in left
                )
        finish[rid] = end + extra
    return {
        "makespan_s": max(finish.values()),
        "undone_of_the_down_robot": undone_down,
        "undone_found": len(found),
        "retried_at_the_end": sum(
            1
            for r in plan["robots"]
            if r["id"] != DOWN
            for s in r["route"]
            for a in s["picks"]
            if a in failed
        ),
    }


def replan_cli(plan_dir: Path, events: Path, out: Path) -> dict[str, float]:
    """``orchard replan`` in a fresh process: wall and CPU seconds (imports included)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "orchard.cli", "replan", str(plan_dir), "--events", str(events)]
    cmd += ["--at", str(AT_S), "--out", str(out), "--no-pictures"]
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2)}


def timed(plan_dir: Path, events: Path, rezone: str) -> tuple[dict[str, Any], dict[str, Any]]:
    c0 = time.process_time()
    result = continuation(plan_dir, events, AT_S, rezone=rezone)
    cpu = time.process_time() - c0
    m = result.data["metrics"]
    picks = sum(len(s["picks"]) for r in result.data["robots"] for s in r["route"])
    row = {
        "rezone": rezone,
        "makespan_s": m["makespan_s"],
        "lower_bound_s": m["makespan_lower_bound_s"],
        "cpu_s": round(cpu, 2),
        "trees_kept": len(result.kept),
        "trees_kept_zones_for_leftovers": len(result.patched),
        "trees_through_tree_stage": len(result.rezoned),
        "apples_to_pick": picks,
        "unreachable": len(result.data["unreachable"]),
        "done": len(result.data["done"]),
    }
    return row, result.data


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--plan", type=Path, help="an existing plan folder (default: plan it now)")
    ap.add_argument("--workers", type=int, default=1, help="for planning the block")
    ap.add_argument("--seed", type=int, default=1, help="of the simulated field")
    args = ap.parse_args()
    start = machine()
    tmp = Path(tempfile.mkdtemp(prefix="orchard-replan-bench-"))
    plan_dir = args.plan
    if plan_dir is None:
        plan_dir = tmp / "plan"
        say("planning tall-spindle-block with 8 robots")
        world, robot = load_world("tall-spindle-block"), load_robot("ur5-lift")
        write_plan(
            plan_world(world, robot, PlanParams(fleet=8), engine=LocalEngine(args.workers)),
            plan_dir,
            pictures=False,
        )
    plan = read_plan(plan_dir)
    model = FieldModel(
        pick_failure=0.1, retries=1, found=0.02, down=(Breakdown(DOWN, AT_S),), seed=args.seed
    )
    events = simulate_plan(plan, model)
    events_path = tmp / "events.jsonl"
    events_path.write_text(events_text(events), encoding="utf-8")
    say(f"{len(events)} events")
    a = no_replanning(plan, events)
    say("(a)", a)
    cli = replan_cli(plan_dir, events_path, tmp / "cli")
    say("orchard replan CLI", cli)
    b, data = timed(plan_dir, events_path, "quick")  # after the CLI: warm caches here too
    b, data = timed(plan_dir, events_path, "quick")
    b_changed, _ = timed(plan_dir, events_path, "changed")
    c, _ = timed(plan_dir, events_path, "all")
    say("(b)", b, "(b')", b_changed, "(c)", c)
    findings = check_plan_folder(tmp / "cli", parent_dir=plan_dir).findings
    say(f"continuation validated: {len(findings)} findings")
    RESULTS.mkdir(parents=True, exist_ok=True)
    draw_gantt(data, RESULTS / "replan_gantt.png", past=plan)
    end = machine()
    original = float(plan["metrics"]["makespan_s"])
    out = {
        "start": start,
        "end": end,
        "plan_makespan_s": original,
        "events": len(events),
        "no_replanning": a,
        "replan_cli": cli,
        "replan": b,
        "replan_changed": b_changed,
        "from_scratch": c,
        "continuation_findings": len(findings),
    }

    def h(s: float) -> str:
        return f"{s:,.0f} s ({s / 3600:.2f} h)"

    command = (
        "`python benchmarks/replan.py --plan PLAN_DIR`, PLAN_DIR written by "
        "`orchard plan tall-spindle-block --fleet 8`"
        if args.plan
        else "`python benchmarks/replan.py` (plans the block with `--fleet 8` first)"
    )
    md = [
        "# Replanning from the field: tall-spindle-block, 8 robots",
        "",
        f"Command: {command}; robot `ur5-lift`, default parameters; simulation and replans "
        "in this process.",
        "",
        f"Field (`orchard simulate`, seed {args.seed}): 10 % pick failures with one retry, 2 % "
        f"found apples, {DOWN} down for good at 2 h, no time noise; {len(events):,} events. "
        f"Replanned at 2 h. The plan's own makespan: {h(original)}.",
        "",
        "| | makespan | lower bound | left undone | replan CPU time |",
        "|---|---|---|---|---|",
        f"| (a) no replanning: own routes, failures again at the end | {h(a['makespan_s'])} | | "
        f"{a['undone_of_the_down_robot']:,} of {DOWN}'s apples + {a['undone_found']} found | |",
        f"| (b) `orchard replan` (`--rezone quick`) | {h(b['makespan_s'])} | "
        f"{h(b['lower_bound_s'])} | 0 ({b['unreachable']} unreachable) | {b['cpu_s']} s |",
        f"| (b') `orchard replan --rezone changed` | {h(b_changed['makespan_s'])} | "
        f"{h(b_changed['lower_bound_s'])} | 0 ({b_changed['unreachable']} unreachable) | "
        f"{b_changed['cpu_s']} s |",
        f"| (c) the rest planned from scratch (`--rezone all`) | {h(c['makespan_s'])} | "
        f"{h(c['lower_bound_s'])} | 0 ({c['unreachable']} unreachable) | {c['cpu_s']} s |",
        "",
        f"- At 2 h: {b['done']:,} apples done, {b['apples_to_pick']:,} to pick. Trees: "
        f"{b['trees_kept']} without an event kept their zones and moves, "
        f"{b['trees_kept_zones_for_leftovers']} kept their zones for the apples left, "
        f"{b['trees_through_tree_stage']} went through the tree stage (a found apple no "
        "zone reached); with `--rezone changed` "
        f"{b_changed['trees_through_tree_stage']} trees, with `--rezone all` "
        f"{c['trees_through_tree_stage']}.",
        f"- (a) retries {a['retried_at_the_end']} failed apples at the end of the routes "
        "(each assumed to succeed) and never picks the found ones nor the broken robot's.",
        f"- `orchard replan` as a command (fresh process, imports included, `--no-pictures`): "
        f"{cli['wall_s']} s wall, {cli['cpu_s']} s CPU. The CPU times in the table are the "
        "library call in this process (second call, so compiled kernels are warm).",
        f"- The continuation of (b) validates with {len(findings)} findings "
        "(`orchard validate` with `--parent`).",
        "- Lower bound: 2 h plus the fleet bound of the remaining work "
        "(`orchard.fleet.makespan_lower_bound`) for the robots that still work.",
        "",
        "![Gantt chart of the continuation, the parent's schedule up to 2 h in grey]"
        "(replan_gantt.png)",
        "",
        f"- {load_note(start, end)}",
        "",
    ]
    write_results("replan", out, "\n".join(md))
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
