"""The same block planned by every engine: wall time and an identical-plan check.

Engines: one process (``LocalEngine(1)``), the local pool (``LocalEngine(N)``)
and a local Dask cluster (``DaskEngine(workers=N)``, its start included in its
wall time and also given apart). The block is a catalog world, or its first
``--rows`` rows x ``--trees`` positions (the same trees: a tree's geometry
depends only on the block seed and its position).

The code measured is a snapshot of the repository's committed ``HEAD``
(``git archive`` of orchard/, worlds/, robots/ into a temporary folder put
first on ``sys.path``; spawned workers inherit it), so edits made while the
benchmark runs cannot mix two versions. ``--working-tree`` measures the
checked-out files instead.

    python benchmarks/engines.py [--world fruiting-wall-block]
        [--rows R] [--trees T] [--fleet M] [--workers 2] [--working-tree]

Writes benchmarks/results/engines.md and engines.json.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import platform
import resource
import subprocess
import sys
import tarfile
import tempfile
import time
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results"


def snapshot_head(into: Path) -> str:
    """Extract HEAD's orchard/, worlds/ and robots/ into ``into``; put it first on sys.path."""
    commit = subprocess.run(
        ["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    archive = subprocess.run(
        ["git", "-C", str(REPO), "archive", "--format=tar", commit, "orchard", "worlds", "robots"],
        capture_output=True,
        check=True,
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    sys.path.insert(0, str(into))
    os.environ["PYTHONPATH"] = os.pathsep.join([str(into), os.environ.get("PYTHONPATH", "")])
    return commit


def cpu_s() -> float:
    """CPU seconds of this process and its reaped children (pool and Dask workers)."""
    own, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def block(name: str, rows: int | None, trees: int | None) -> Any:
    """The catalog block ``name``, or its first ``rows`` x ``trees`` positions."""
    from orchard.catalog import resolve
    from orchard.world import load_world, tile_orchard

    if rows is None and trees is None:
        return load_world(name)
    spec = tomllib.loads(Path(resolve("worlds", name)).read_text(encoding="utf-8"))
    o = spec["orchard"]
    r = min(rows or o["rows"], o["rows"])
    t = min(trees or o["trees_per_row"], o["trees_per_row"])
    return tile_orchard(
        f"{spec.get('name', name)}[{r}x{t}]",
        rows=r,
        trees_per_row=t,
        row_spacing_m=o["row_spacing_m"],
        tree_spacing_m=o["tree_spacing_m"],
        form=o["form"],
        seed=spec.get("seed", 0),
        headland_m=o.get("headland_m", 5.0),
        missing=[m for m in o.get("missing", []) if m[0] < r and m[1] < t],
        missing_fraction=o.get("missing_fraction", 0.0),
        origin=o.get("origin", (0.0, 0.0)),
    )


def timed_plan(world: Any, robot: Any, params: Any, engine: Any) -> dict[str, Any]:
    """Wall time of ``plan_world`` + ``plan_json``, and of its per-tree stage alone."""
    from orchard.plan.pipeline import plan_world
    from orchard.plan.planfile import plan_json

    start = time.perf_counter()
    trees_done: list[float] = []

    def progress(done: int, total: int, *_: Any) -> None:
        if done == total:
            trees_done.append(time.perf_counter() - start)

    text = plan_json(plan_world(world, robot, params, engine=engine, progress=progress))
    return {"wall_s": time.perf_counter() - start, "trees_s": trees_done[-1], "text": text}


def run_dask(world: Any, robot: Any, params: Any, workers: int) -> dict[str, Any]:
    """Like ``timed_plan``, with the local cluster's start and stop in the wall time."""
    import orchard
    from orchard.engine.dask_engine import DaskEngine

    start = time.perf_counter()
    with DaskEngine(workers=workers) as engine:
        startup_s = time.perf_counter() - start
        where = set(engine.client.run(lambda: __import__("orchard").__file__).values())
        assert where == {orchard.__file__}, f"workers import orchard from {where}"
        r = timed_plan(world, robot, params, engine)
    return {**r, "wall_s": time.perf_counter() - start, "cluster_start_s": startup_s}


def measure(args: argparse.Namespace) -> dict[str, Any]:
    from orchard.engine.local import LocalEngine
    from orchard.fleet import load_robot
    from orchard.params import PlanParams

    world = block(args.world, args.rows, args.trees)
    robot = load_robot(args.robot)
    params = PlanParams(fleet=args.fleet)
    n = args.workers
    runs: dict[str, Callable[[], dict[str, Any]]] = {
        "serial (LocalEngine(1))": lambda: timed_plan(world, robot, params, LocalEngine(1)),
        f"local pool (LocalEngine({n}))": lambda: timed_plan(world, robot, params, LocalEngine(n)),
        f"Dask LocalCluster (DaskEngine(workers={n}))": lambda: run_dask(world, robot, params, n),
    }
    load_before = os.getloadavg()
    results = {}
    for label, run in runs.items():
        print(f"{label} ...", flush=True)
        cpu_before = cpu_s()
        r = run()
        r["cpu_s"] = cpu_s() - cpu_before
        r["sha256"] = hashlib.sha256(r.pop("text").encode()).hexdigest()
        results[label] = {k: (round(v, 2) if isinstance(v, float) else v) for k, v in r.items()}
        print(f"  {r['wall_s']:.1f} s (trees {r['trees_s']:.1f} s)  {r['sha256'][:16]}", flush=True)
    return {
        "world": world.name,
        "trees": len(world.trees),
        "trees_with_apples": sum(1 for t in world.trees if t.n_apples),
        "apples": world.n_apples,
        "robot": args.robot,
        "fleet": args.fleet,
        "workers": n,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "loadavg_1min_before_after": [round(load_before[0], 2), round(os.getloadavg()[0], 2)],
        "identical_plan_json": len({r["sha256"] for r in results.values()}) == 1,
        "runs": results,
    }


def markdown(report: dict[str, Any], command: str) -> str:
    runs = list(report["runs"].items())
    serial = runs[0][1]
    load = report["loadavg_1min_before_after"]
    lines = [
        "# Engines: one block, three engines",
        "",
        f"World `{report['world']}`: {report['trees']} trees ({report['trees_with_apples']} "
        f"with apples), {report['apples']} apples; robot `{report['robot']}`, fleet "
        f"{report['fleet']}; {report['workers']} workers; {report['cores']} cores, shared with "
        f"other jobs (1-min load average {load[0]} before, {load[1]} after). Code: "
        f"{report['code']}.",
        "",
        "| engine | wall time (s) | per-tree stage (s) | CPU (s) | cores used (CPU / wall) "
        "| speed-up, wall | speed-up, per-tree stage | plan.json sha256 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, r in runs:
        start = r.get("cluster_start_s")
        extra = f" (incl. cluster start {start:.1f} s)" if start is not None else ""
        lines.append(
            f"| {label} | {r['wall_s']:.1f}{extra} | {r['trees_s']:.1f} | {r['cpu_s']:.1f} | "
            f"{r['cpu_s'] / r['wall_s']:.2f} | "
            f"{serial['wall_s'] / r['wall_s']:.2f}x | {serial['trees_s'] / r['trees_s']:.2f}x | "
            f"`{r['sha256'][:16]}` |"
        )
    same = "yes" if report["identical_plan_json"] else "NO"
    lines += [
        "",
        f"Identical plan.json bytes across engines: **{same}**.",
        "",
        "Wall time covers the whole `plan_world` call and `plan_json`; the per-tree stage (the",
        "part an engine runs) ends when the last tree arrives; the rest (fleet split,",
        "schedules, plan text) runs in the main process whatever the engine. Pool and Dask",
        "wall times include starting their worker processes (each imports orchard, numpy,",
        "scipy, trimesh, FCL and OMPL): pool workers import during the per-tree stage, Dask",
        "workers during the cluster start (the engine preloads orchard there). CPU is this",
        "process plus its worker processes (user + system); on a machine shared with other",
        'jobs, "cores used" shows how much of the 2 cores each run actually got, which',
        "bounds its speed-up.",
        "",
        "```",
        command,
        "```",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default="fruiting-wall-block")
    ap.add_argument("--rows", type=int)
    ap.add_argument("--trees", type=int, help="positions per row")
    ap.add_argument("--robot", default="ur5-lift")
    ap.add_argument("--fleet", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--working-tree", action="store_true", help="measure unsnapshotted files")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="orchard-bench-") as tmp:
        code = "working tree" if args.working_tree else f"commit {snapshot_head(Path(tmp))[:12]}"
        report = {**measure(args), "code": code}
    command = "python benchmarks/engines.py " + " ".join(sys.argv[1:])
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "engines.json").write_text(
        json.dumps({**report, "command": command}, indent=2) + "\n", encoding="utf-8"
    )
    (RESULTS / "engines.md").write_text(markdown(report, command), encoding="utf-8")
    print(f"identical: {report['identical_plan_json']}; wrote {RESULTS / 'engines.md'}")


if __name__ == "__main__":
    main()
