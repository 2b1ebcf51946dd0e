"""A whole farm block, end to end: more than 100,000 apples planned, written and validated.

Unlike scaling.py's small blocks, this is the farm itself: tile_orchard -> plan_world
(local pool) -> write_plan -> validate_plan, each phase timed (the plan phase split
into the per-tree stage and what follows it) with its CPU time (this process and its
workers) and its peak memory: this process's and the largest worker's resident set,
sampled from /proc while the phase runs, with the parent's resident set at the
phase's start. As in ``orchard plan``, the folder is written in the process that
planned, its helper forked by the planner's fork server; the validator starts as a
fresh ``orchard validate`` would, with a fork server of its own, on a pool of the same
number of workers when it takes an ``engine`` (or ``workers``) argument.

The previous figures are read from the committed results file (``git show
HEAD:benchmarks/results/farm.json``, else the file on disk) before it is
overwritten, and kept in the table as the first row, for comparison.

    python benchmarks/farm.py [--rows 16] [--trees-per-row 45] [--fleet 16] [--workers 2]

Writes benchmarks/results/farm.md and farm.json.
"""

from __future__ import annotations

import argparse
import inspect
import json
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from _common import (
    RESULTS,
    MemorySampler,
    load_note,
    machine,
    peak_rss_mb,
    say,
    write_results,
)

from orchard import load_robot, plan_world, validate_plan, write_plan
from orchard.engine import LocalEngine
from orchard.params import PlanParams
from orchard.world import tile_orchard

REPO = Path(__file__).resolve().parent.parent


def previous_figures() -> dict[str, Any] | None:
    """farm.json as committed at HEAD (else as on disk), or None."""
    done = subprocess.run(
        ["git", "-C", str(REPO), "show", "HEAD:benchmarks/results/farm.json"],
        capture_output=True,
        text=True,
    )
    text = done.stdout if done.returncode == 0 else None
    if text is None and (RESULTS / "farm.json").is_file():
        text = (RESULTS / "farm.json").read_text(encoding="utf-8")
    try:
        data = json.loads(text) if text else None
    except json.JSONDecodeError:
        return None
    if isinstance(data, dict):
        data.pop("previous", None)  # one run back, not a chain
        return data
    return None


def phase(name: str, run: Callable[[], Any], **sampler: bool) -> tuple[Any, dict[str, Any]]:
    """Run one phase; its result and its figures (wall, CPU, memory). ``sampler``: the
    fork server's handling (:class:`MemorySampler`'s ``fresh_server``, ``end_server``)."""
    say(f"{name} ...")
    t0 = time.perf_counter()
    with MemorySampler(**sampler) as mem:
        start_mb = mem.parent_mb
        result = run()
    wall = time.perf_counter() - t0
    figures = {
        "wall_s": round(wall, 1),
        "cpu_s": round(mem.cpu_s, 1),
        "parent_start_mb": round(start_mb),
        "parent_peak_mb": round(mem.parent_mb),
        "worker_peak_mb": round(mem.worker_mb),
        "workers_seen": len(mem.workers),
    }
    say(f"{name}: {wall:.1f} s, parent {mem.parent_mb:.0f} MB, worker {mem.worker_mb:.0f} MB")
    return result, figures


def validate(out: Path, workers: int) -> list[Any]:
    """``validate_plan`` of the folder, on a pool of ``workers`` when the validator takes
    an ``engine`` (or ``workers``), else as it runs by default."""
    params = inspect.signature(validate_plan).parameters
    if "engine" in params:
        return list(validate_plan(out, engine=LocalEngine(workers)))  # type: ignore[call-arg]
    if "workers" in params:
        return list(validate_plan(out, workers=workers))  # type: ignore[call-arg]
    return list(validate_plan(out))


def _mb(x: Any) -> str:
    return "-" if x is None else f"{x:,}"


def table_row(label: str, d: dict[str, Any]) -> str:
    """One line of the comparison table from a farm.json (old ones lack the phases)."""
    ph = d.get("phases", {})

    def mem(key: str) -> str:
        p = ph.get(key, {})
        if not p:
            return "-"
        return f"{_mb(p.get('parent_peak_mb'))} / {_mb(p.get('worker_peak_mb'))}"

    total = d.get("total_s", round(d["plan_s"] + d["write_s"] + d["validate_s"], 1))
    trees = ph.get("plan", {}).get("tree_stage_s")
    plan_cell = f"{d['plan_s']:.1f} s" + (f" (trees {trees:.1f} s)" if trees is not None else "")
    return (
        f"| {label} | {d['trees']} | {d['apples']:,} | {d['robots']} | {plan_cell} | "
        f"{d['write_s']:.1f} s | {d['validate_s']:.1f} s | **{total:.1f} s** | "
        f"{mem('plan')} | {mem('write')} | {mem('validate')} | "
        f"{_mb(d.get('peak_parent_mb'))} / {_mb(d.get('peak_worker_mb'))} | "
        f"{d.get('plan_json_mb', '-')} MB | {d.get('scene_glb_mb', '-')} MB | "
        f"{d['zones']:,} | {d['unreachable']} | {d['makespan_s']:,.0f} s | "
        f"{d['efficiency']:.3f} | {d['validator_findings']} | "
        f"{d.get('machine', {}).get('load_1min', '-')} |"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--rows", type=int, default=16)
    ap.add_argument("--trees-per-row", type=int, default=45)
    ap.add_argument("--fleet", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    previous = previous_figures()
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
    trees_s = [0.0]

    def progress(k: int, total: int, counters: dict[str, int]) -> None:
        if k == total:
            trees_s[0] = time.perf_counter() - t0
        if k - done[0] >= 50 or k == total:
            done[0] = k
            say(f"  {k}/{total} trees, {time.perf_counter() - t0:.0f} s")

    plan, plan_ph = phase(
        "plan",
        lambda: plan_world(
            world,
            robot,
            PlanParams(fleet=args.fleet, seed=0),
            engine=LocalEngine(args.workers),
            progress=progress,
        ),
        end_server=False,  # `orchard plan` writes its folder beside the planner's server
    )
    plan_ph["tree_stage_s"] = round(trees_s[0], 1)
    plan_ph["after_trees_s"] = round(plan_ph["wall_s"] - trees_s[0], 1)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "farm"
        _, write_ph = phase("write", lambda: write_plan(plan, out), fresh_server=False)
        files_mb = {p.name: p.stat().st_size / 2**20 for p in out.iterdir() if p.is_file()}
        findings, validate_ph = phase("validate", lambda: validate(out, args.workers))
    m = plan.metrics
    total_s = plan_ph["wall_s"] + write_ph["wall_s"] + validate_ph["wall_s"]
    data = {
        "trees": len(world.trees),
        "apples": world.n_apples,
        "robots": args.fleet,
        "workers": args.workers,
        "plan_s": plan_ph["wall_s"],
        "write_s": write_ph["wall_s"],
        "validate_s": validate_ph["wall_s"],
        "total_s": round(total_s, 1),
        "phases": {"plan": plan_ph, "write": write_ph, "validate": validate_ph},
        "files_mb": {k: round(v, 1) for k, v in sorted(files_mb.items())},
        "plan_json_mb": round(files_mb.get("plan.json", 0.0), 1),
        "scene_glb_mb": round(files_mb.get("scene.glb", 0.0), 1),
        "peak_parent_mb": round(peak_rss_mb()),
        "peak_worker_mb": max(plan_ph["worker_peak_mb"], validate_ph["worker_peak_mb"]),
        "zones": m.zones,
        "zones_lower_bound": m.zones_lower_bound,
        "unreachable": m.unreachable,
        "ompl_calls": m.ompl_calls,
        "makespan_s": round(m.makespan_s, 1),
        "makespan_lower_bound_s": round(m.makespan_lower_bound_s, 1),
        "efficiency": round(m.efficiency, 3),
        "validator_findings": len(findings),
        "machine": start,
        "previous": previous,
    }
    end = machine()
    rows = [table_row(f"this commit ({start['commit']})", data)]
    if previous is not None:
        commit = previous.get("machine", {}).get("commit", "?")
        rows.insert(0, table_row(f"previous ({commit})", previous))
    md = "\n".join(
        [
            "# A whole farm block, end to end",
            "",
            f"Command: `python benchmarks/farm.py --rows {args.rows} "
            f"--trees-per-row {args.trees_per_row} --fleet {args.fleet} "
            f"--workers {args.workers}`. Tall-spindle rows 3.5 m apart, trees 1 m apart, "
            "robot `ur5-lift`, default parameters. Every tree planned (no copies). "
            "Target: plan + write + validate under 60 s, parent under 1.5 GB, workers under "
            "300 MB, 0 findings.",
            "",
            "| run | trees | apples | robots | plan | write | validate | total | plan MB "
            "(parent / worker) | write MB | validate MB | peak MB (parent / worker) | "
            "plan.json | scene.glb | zones | unreachable | makespan | efficiency | findings "
            "| load |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
            *rows,
            "",
            "Phase memory: the peak resident set of this process / of the largest child "
            "process while the phase ran (sampled from /proc every 50 ms; with no pool running "
            "the largest child is multiprocessing's resource tracker, about 12 MB); peak MB: "
            "the whole run's "
            "(`getrusage`). The previous run's file has no phase figures where it shows '-'. "
            "Load: 1-minute load average at the start. As `orchard plan` does, the write "
            "phase forks its helper from the plan phase's fork server (plan and write in one "
            "process; the server's CPU counted where it is used); the validate phase starts "
            "with none, as a fresh `orchard validate` does.",
            "",
            "Phases (this run): "
            + "; ".join(
                f"{name} {p['wall_s']:.1f} s wall, {p['cpu_s']:.1f} s CPU, parent "
                f"{p['parent_start_mb']} MB at start"
                for name, p in data["phases"].items()
            )
            + f". Plan phase: per-tree stage {plan_ph['tree_stage_s']:.1f} s, then "
            f"{plan_ph['after_trees_s']:.1f} s (fleet stage, metrics). Files: "
            + ", ".join(f"{k} {v:.1f} MB" for k, v in data["files_mb"].items())
            + ".",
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
