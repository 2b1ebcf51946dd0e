"""CPU per call of orchard.tours.tour_of_points: this tree against an earlier commit.

The apple-tour call of the tree stage: a shoulder point 0.8 m from the centre of a
0.85 m ball of n apples, ``tour_of_points(pts, start=0, closed=True, seed=0)`` with
the default effort, n = 5, 10, 12, 20, 30, 60, 120, 300 (10 instances each). The
earlier commit (``--before``, default: the last commit with the pure-Python search) is
exported with ``git archive`` into a temporary folder; both trees are measured by the
same worker code in fresh processes, alternating before/after for ``ROUNDS`` rounds
(the machine is shared: the median round is reported, the load is recorded with
``uptime`` before and after). The worker also reports the first-call cost of a fresh
process (importing orchard.tours, then the first heuristic and the first Held-Karp
call), which includes loading numba's cached machine code where the tree uses numba,
and the tour lengths, so the two trees' quality can be compared on the same instances.
Each size is also timed at ``effort=200`` (``PlanParams.tour_effort``).

``--stage WORLD`` instead plans a catalog world with the whole pipeline in one process
(``LocalEngine(1)``, robot ur5-lift, default ``PlanParams``) in both trees and reports
the process CPU of the plan and the CPU spent inside the tree stage's
``tour_of_points`` and ``lazy_tour`` calls (wrapped where ``orchard.plan.tree_stage``
imported them), and the total arm path. Written to tours_speed_stage.md/json.

Run: python benchmarks/tours_speed.py [--before REF] [--stage WORLD]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results"
BEFORE = "8c488ab"
SIZES = [5, 10, 12, 20, 30, 60, 120, 300]
INSTANCES = 10
ROUNDS = 3
PLAN_EFFORT = 200
"""``PlanParams.tour_effort`` default: the kick budget the tree stage is to pass."""


def apples(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng([n, seed, 8])
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    ball = v * (0.85 * rng.random(n) ** (1 / 3))[:, None]
    return np.vstack([[0.0, -0.8, 0.0], ball])


def worker() -> None:
    """Measure the orchard on PYTHONPATH; print one JSON line."""
    c0 = time.process_time()
    from orchard.tours import tour_of_points

    c1 = time.process_time()
    tour_of_points(apples(30, 99), start=0, closed=True, seed=0)
    c2 = time.process_time()
    tour_of_points(apples(10, 99), start=0, closed=True, seed=0)
    c3 = time.process_time()
    first = {"import_s": c1 - c0, "first_heuristic_s": c2 - c1, "first_exact_s": c3 - c2}
    result: dict = {"first": first}
    for key, effort in (("default", None), ("plan", PLAN_EFFORT)):
        cpu, lengths = {}, {}
        for n in SIZES:
            inst = [apples(n, s) for s in range(INSTANCES)]
            reps = max(1, int(200 / n))  # enough calls per size for a stable mean
            t0 = time.process_time()
            for _ in range(reps):
                out = [tour_of_points(p, start=0, closed=True, seed=0, effort=effort) for p in inst]
            cpu[n] = (time.process_time() - t0) / (reps * INSTANCES)
            lengths[n] = [t.length for t in out]
        result[key] = {"cpu_s": cpu, "lengths": lengths}
    print(json.dumps(result))


def stage_worker(world_name: str) -> None:
    """Plan ``world_name`` with the orchard on PYTHONPATH; print one JSON line."""
    import orchard.plan.tree_stage as ts
    from orchard.engine import LocalEngine
    from orchard.fleet import load_robot
    from orchard.params import PlanParams
    from orchard.plan.pipeline import plan_world
    from orchard.world import load_world

    acc = {"apple_tour_cpu_s": 0.0, "apple_tour_calls": 0, "zone_tour_cpu_s": 0.0}
    tour_of_points, lazy_tour = ts.tour_of_points, ts.lazy_tour

    def timed_apples(*a, **k):
        c = time.process_time()
        r = tour_of_points(*a, **k)
        acc["apple_tour_cpu_s"] += time.process_time() - c
        acc["apple_tour_calls"] += 1
        return r

    def timed_zones(*a, **k):
        c = time.process_time()
        r = lazy_tour(*a, **k)
        acc["zone_tour_cpu_s"] += time.process_time() - c
        return r

    ts.tour_of_points, ts.lazy_tour = timed_apples, timed_zones
    world = load_world(world_name)
    robot = load_robot("ur5-lift")
    c0 = time.process_time()
    plan = plan_world(world, robot, PlanParams(), engine=LocalEngine(1))
    acc["plan_cpu_s"] = time.process_time() - c0
    acc["arm_m"] = sum(z.arm_m for t in plan.trees for z in t.zones)
    acc["apples"] = sum(len(z.picks) for t in plan.trees for z in t.zones)
    print(json.dumps(acc))


def measure(tree: Path, *extra: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run(
        [sys.executable, __file__, "--worker", *extra],
        env=env,
        check=True,
        capture_output=True,
        text=True,
        cwd=tree,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", default=BEFORE)
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--stage", default=None, help="catalog world to plan instead")
    args = ap.parse_args()
    if args.worker:
        if args.stage:
            stage_worker(args.stage)
        else:
            worker()
        return
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
    ).stdout.strip()
    load_before = uptime()
    runs: dict[str, list[dict]] = {"before": [], "after": []}
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp)
        archive = subprocess.run(
            ["git", "archive", args.before, "orchard", "worlds", "robots"],
            capture_output=True,
            check=True,
            cwd=ROOT,
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
        measure(ROOT)  # compile / load numba's cache once, outside the rounds
        if args.stage:
            stage = {name: measure(tree, "--stage", args.stage) for name, tree in
                     (("before", old), ("after", ROOT))}  # fmt: skip
            write_stage(args.before, head, args.stage, load_before, uptime(), stage)
            return
        for r in range(ROUNDS):
            for name, tree in (("before", old), ("after", ROOT)):
                runs[name].append(measure(tree))
                print(f"round {r} {name} done", flush=True)
    load_after = uptime()
    write(args.before, head, load_before, load_after, runs)


def write(before: str, head: str, load0: str, load1: str, runs: dict[str, list[dict]]) -> None:
    def med(name: str, n: int, key: str = "default") -> float:
        return float(np.median([run[key]["cpu_s"][str(n)] for run in runs[name]]))

    def first(name: str, key: str) -> float:
        return float(np.median([run["first"][key] for run in runs[name]]))

    rows = []
    for n in SIZES:
        lb = np.array(runs["before"][0]["default"]["lengths"][str(n)])
        la = np.array(runs["after"][0]["default"]["lengths"][str(n)])
        lp = np.array(runs["after"][0]["plan"]["lengths"][str(n)])
        rows.append(
            {
                "apples": n,
                "before_cpu_ms": 1e3 * med("before", n),
                "after_cpu_ms": 1e3 * med("after", n),
                "speedup": med("before", n) / med("after", n),
                "length_ratio_mean": float(np.mean(la / lb)),
                "length_ratio_max": float(np.max(la / lb)),
                "before_plan_cpu_ms": 1e3 * med("before", n, "plan"),
                "after_plan_cpu_ms": 1e3 * med("after", n, "plan"),
                "plan_vs_before_default_speedup": med("before", n) / med("after", n, "plan"),
                "plan_length_ratio_mean": float(np.mean(lp / lb)),
            }
        )
    firsts = {
        name: {k: first(name, k) for k in ("import_s", "first_heuristic_s", "first_exact_s")}
        for name in runs
    }
    meta = {
        "command": "python benchmarks/tours_speed.py",
        "before": before,
        "after": head,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "instances": INSTANCES,
        "rounds": ROUNDS,
        "uptime_start": load0,
        "uptime_end": load1,
    }
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "tours_speed.json").write_text(
        json.dumps({"meta": meta, "rows": rows, "first_call": firsts, "runs": runs}, indent=1)
        + "\n"
    )
    lines = [
        "# Tours: CPU per tour_of_points call, before and after",
        "",
        f"Command: `{meta['command']}` (Python {meta['python']}, {meta['machine']}). "
        f"Before = `{before}`, after = `{head}` (the tree measured, possibly with "
        "uncommitted changes).",
        f"Load: start `{load0}`; end `{load1}` (2 cores shared with other developers).",
        "",
        "Apple tour of the tree stage: shoulder + n apples in a 0.85 m ball, closed from the",
        f"shoulder, seed 0, default effort; {INSTANCES} instances per n; process CPU time per",
        f"call, median of {ROUNDS} alternating rounds in fresh processes. Length ratio = after",
        "/ before on the same instances (below 1: the new tour is shorter).",
        "",
        f"Effort {PLAN_EFFORT} columns: the same calls with `effort={PLAN_EFFORT}`"
        " (`PlanParams.tour_effort`); `vs before` = before at default effort / after at",
        f"effort {PLAN_EFFORT}; its length ratio is against before at default effort.",
        "Held-Karp answers n + 1 <= 13 points, where effort is ignored.",
        "",
        "| apples | before CPU ms | after CPU ms | speed-up | length ratio mean | max "
        f"| before @{PLAN_EFFORT} ms | after @{PLAN_EFFORT} ms | @{PLAN_EFFORT} vs before "
        f"| @{PLAN_EFFORT} length ratio mean |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['apples']} | {r['before_cpu_ms']:.3f} | {r['after_cpu_ms']:.3f} | "
            f"{r['speedup']:.1f}x | {r['length_ratio_mean']:.5f} | {r['length_ratio_max']:.5f} | "
            f"{r['before_plan_cpu_ms']:.3f} | {r['after_plan_cpu_ms']:.3f} | "
            f"{r['plan_vs_before_default_speedup']:.1f}x | {r['plan_length_ratio_mean']:.5f} |"
        )
    lines += [
        "",
        "First call in a fresh process (CPU s, median of the rounds): import of",
        "orchard.tours, then the first heuristic call (n = 30) and the first exact call",
        "(n = 10); for the numba tree this includes loading the cached machine code.",
        "",
        "| tree | import s | first heuristic s | first exact s |",
        "|---|---|---|---|",
    ]
    for name, f in firsts.items():
        lines.append(
            f"| {name} | {f['import_s']:.3f} | {f['first_heuristic_s']:.3f} | "
            f"{f['first_exact_s']:.3f} |"
        )
    (OUT / "tours_speed.md").write_text("\n".join(lines) + "\n")


def write_stage(before: str, head: str, world: str, load0: str, load1: str, runs: dict) -> None:
    meta = {
        "command": f"python benchmarks/tours_speed.py --stage {world}",
        "before": before,
        "after": head,
        "uptime_start": load0,
        "uptime_end": load1,
    }
    (OUT / "tours_speed_stage.json").write_text(
        json.dumps({"meta": meta, "runs": runs}, indent=1) + "\n"
    )
    lines = [
        f"# Tours inside the plan of {world}, before and after",
        "",
        f"Command: `{meta['command']}`. Before = `{before}`, after = `{head}`.",
        f"Load: start `{load0}`; end `{load1}`.",
        "Whole pipeline in one process (LocalEngine(1), ur5-lift, default PlanParams);",
        "process CPU seconds. Zone tours = `lazy_tour`, including its real-cost (FCL/OMPL)",
        "move evaluations. The after run includes numba's one-off load (about 0.3 s).",
        "",
        "| tree | plan CPU s | apple tours CPU s | apple tour calls | ms per call "
        "| zone tours CPU s | apples picked | arm path m |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, r in runs.items():
        lines.append(
            f"| {name} | {r['plan_cpu_s']:.2f} | {r['apple_tour_cpu_s']:.2f} | "
            f"{r['apple_tour_calls']} | "
            f"{1e3 * r['apple_tour_cpu_s'] / max(1, r['apple_tour_calls']):.2f} | "
            f"{r['zone_tour_cpu_s']:.2f} | {r['apples']} | {r['arm_m']:.3f} |"
        )
    (OUT / "tours_speed_stage.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
