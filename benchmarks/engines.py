"""The same block planned by every engine: wall time and an identical-plan check.

Engines: one process (``LocalEngine(1)``), the local pool (``LocalEngine(N)``),
a local Dask cluster (``DaskEngine(workers=N)``, its start included in its
wall time and also given apart), and a real multi-process Dask cluster on
127.0.0.1: the benchmark starts ``dask scheduler`` and N ``dask worker``
processes (random free ports, one thread each, no nanny), runs ``orchard plan
WORLD --engine dask --scheduler tcp://127.0.0.1:PORT`` as a command, checks its
plan.json against the local plans byte for byte, reads the workers' peak memory
and stops and removes everything. The block is a catalog world, or its first
``--rows`` rows x ``--trees`` positions (the same trees: a tree's geometry
depends only on the block seed and its position).

The code measured is a snapshot of the repository's committed ``HEAD``
(``git archive`` of orchard/, worlds/, robots/ into a temporary folder put
first on ``sys.path``; spawned workers inherit it), so edits made while the
benchmark runs cannot mix two versions. ``--working-tree`` measures the
checked-out files instead. Before any timed run the snapshot's numba kernels
are compiled once (a two-tree plan in this process and one in a pool, timed apart as
the warm-up): a fresh
snapshot has no numba cache, and the first run would otherwise pay ~9 s of
compilation that every later run, and every worker, loads from the cache.

    python benchmarks/engines.py [--world fruiting-wall-block]
        [--rows R] [--trees T] [--fleet M] [--workers 2] [--working-tree] [--no-cluster]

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
import shutil
import signal
import socket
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


def warm_up(world_name: str, robot: Any, params: Any, workers: int) -> float:
    """Plan the block's first trees in this process and in a pool (compiles the numba
    kernels into the snapshot's cache, for the parent's read-only arrays and the workers'
    unpickled ones alike); its wall time."""
    from orchard.engine.local import LocalEngine
    from orchard.plan.pipeline import plan_world

    start = time.perf_counter()
    plan_world(block(world_name, 1, 2), robot, params)
    plan_world(block(world_name, 1, workers), robot, params, engine=LocalEngine(workers))
    return time.perf_counter() - start


def free_port() -> int:
    """A TCP port free on 127.0.0.1 right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def world_toml(name: str, rows: int | None, trees: int | None, into: Path) -> str:
    """What ``orchard plan`` is given for ``block(name, rows, trees)``: the catalog name,
    or a world TOML of the first rows x positions (same name, seed and trees)."""
    from orchard.catalog import resolve

    if rows is None and trees is None:
        return name
    spec = tomllib.loads(Path(resolve("worlds", name)).read_text(encoding="utf-8"))
    o = spec["orchard"]
    r = min(rows or o["rows"], o["rows"])
    t = min(trees or o["trees_per_row"], o["trees_per_row"])
    missing = [m for m in o.get("missing", []) if m[0] < r and m[1] < t]
    lines = [f'name = "{spec.get("name", name)}[{r}x{t}]"', f"seed = {spec.get('seed', 0)}", ""]
    lines += ["[orchard]", f"rows = {r}", f"trees_per_row = {t}"]
    for key, value in o.items():
        if key not in ("rows", "trees_per_row", "missing"):
            lines.append(f"{key} = {json.dumps(value)}")
    lines.append(f"missing = {json.dumps(missing)}")
    path = into / "world.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def peak_mb(pid: int) -> float:
    """Peak resident memory (VmHWM) of the running process ``pid``, in MB (0 if gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def stop(procs: list[subprocess.Popen[bytes]]) -> None:
    """SIGTERM every process, then SIGKILL whatever is still there after 10 s."""
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def proc_cpu_s(pid: int) -> float:
    """User + system CPU seconds of the running process ``pid`` so far (0 if gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def self_cpu_s() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime


def children_cpu_s() -> float:
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return kids.ru_utime + kids.ru_stime


def run_cluster(
    args: argparse.Namespace, world: Any, robot: Any, params: Any, workers: int, tmp: Path
) -> dict[str, Any]:
    """A scheduler and ``workers`` worker processes started on 127.0.0.1 (and stopped
    after): first ``DaskEngine("tcp://...")`` from this process (cold workers, timed like
    the other rows), then the ``orchard plan --scheduler`` command on the same cluster
    (its row under ``"command"``). CPU: this process, the command and the workers
    (read from /proc), per run; the workers' peaks."""
    import distributed

    from orchard.engine.dask_engine import DaskEngine

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp / "dask-logs"
    logs.mkdir()
    procs: list[subprocess.Popen[bytes]] = []
    dask_cli = [sys.executable, "-m", "dask"]

    def spawn(name: str, argv: list[str]) -> subprocess.Popen[bytes]:
        with (logs / f"{name}.log").open("wb") as log:
            p = subprocess.Popen(argv, cwd=tmp, stdout=log, stderr=subprocess.STDOUT)
        procs.append(p)
        return p

    start = time.perf_counter()
    try:
        spawn("scheduler", [*dask_cli, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                            "--no-dashboard"])  # fmt: skip
        worker_procs = [
            spawn(
                f"worker{k}",
                [
                    *dask_cli,
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--memory-limit",
                    "0",
                    "--name",
                    f"w{k}",
                    "--local-directory",
                    str(tmp / f"w{k}"),
                ],
            )  # fmt: skip
            for k in range(workers)
        ]
        with distributed.Client(address, timeout=60) as client:
            client.wait_for_workers(workers, timeout=120)
            where = set(client.run(lambda: __import__("orchard").__file__).values())
        startup_s = time.perf_counter() - start
        import orchard

        assert where == {orchard.__file__}, f"cluster workers import orchard from {where}"
        pids = [p.pid for p in worker_procs]
        c0, s0 = sum(proc_cpu_s(pid) for pid in pids), self_cpu_s()
        with DaskEngine(address) as engine:
            direct = timed_plan(world, robot, params, engine)
        c1, s1 = sum(proc_cpu_s(pid) for pid in pids), self_cpu_s()
        direct["cpu_s"] = (c1 - c0) + (s1 - s0)
        out = tmp / "cluster-plan"
        command = [sys.executable, "-m", "orchard.cli", "plan",
                   world_toml(args.world, args.rows, args.trees, tmp),
                   "--robot", args.robot, "--fleet", str(args.fleet), "--engine", "dask",
                   "--scheduler", address, "--out", str(out), "--quiet"]  # fmt: skip
        t0, k0 = time.perf_counter(), children_cpu_s()
        done = subprocess.run(command, cwd=tmp, capture_output=True, text=True)
        plan_s = time.perf_counter() - t0
        if done.returncode != 0:
            raise SystemExit(f"orchard plan --scheduler failed: {done.stderr.strip()}")
        c2 = sum(proc_cpu_s(pid) for pid in pids)
        command_cpu_s = (children_cpu_s() - k0) + (c2 - c1)
        worker_mb = [round(peak_mb(pid)) for pid in pids]
        text = without_digest(out)
    finally:
        stop(procs)
        shutil.rmtree(logs, ignore_errors=True)
    return {
        **direct,
        "external": True,
        "cluster_start_s": startup_s,
        "worker_peak_mb": worker_mb,
        "command": {
            "wall_s": plan_s,
            "cpu_s": command_cpu_s,
            "worker_peak_mb": worker_mb,
            "text": text,
        },
    }


def without_digest(folder: Path) -> str:
    """The folder's plan.json without its ``obstacles_sha256`` line (the in-memory plans
    have none), once that line is checked to be the obstacle file's digest."""
    from orchard.digest import file_sha256

    text = (folder / "plan.json").read_text(encoding="utf-8")
    line = f' "obstacles_sha256": "{file_sha256(folder / "obstacles.ply")}",\n'
    if text.count(line) != 1:
        raise SystemExit(f"{folder / 'plan.json'}: obstacles_sha256 is not its obstacle file's")
    return text.replace(line, "")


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


def pool_run(world: Any, robot: Any, params: Any, workers: int) -> dict[str, Any]:
    """``timed_plan`` with the pool, and its largest worker's peak memory (sampled)."""
    from _common import MemorySampler

    from orchard.engine.local import LocalEngine

    with MemorySampler() as mem:
        r = timed_plan(world, robot, params, LocalEngine(workers))
    return {**r, "worker_peak_mb": [round(mem.worker_mb)]}


def measure(args: argparse.Namespace, tmp: Path) -> dict[str, Any]:
    from _common import stop_fork_server

    from orchard.engine.local import LocalEngine
    from orchard.fleet import load_robot
    from orchard.params import PlanParams

    world = block(args.world, args.rows, args.trees)
    robot = load_robot(args.robot)
    params = PlanParams(fleet=args.fleet)
    n = args.workers
    runs: dict[str, Callable[[], dict[str, Any]]] = {
        "serial (LocalEngine(1))": lambda: timed_plan(world, robot, params, LocalEngine(1)),
        f"local pool (LocalEngine({n}))": lambda: pool_run(world, robot, params, n),
        f"Dask LocalCluster (DaskEngine(workers={n}))": lambda: run_dask(world, robot, params, n),
    }
    cluster_label = f"Dask cluster on 127.0.0.1 ({n} `dask worker`s, DaskEngine(tcp://...))"
    command_label = "same cluster, `orchard plan --engine dask --scheduler` (workers warm)"
    if args.cluster:
        runs[cluster_label] = lambda: run_cluster(args, world, robot, params, n, tmp)
    load_before = os.getloadavg()
    print("warm-up (numba kernels compiled into the snapshot's cache) ...", flush=True)
    warm_up_s = warm_up(args.world, robot, params, n)
    print(f"  {warm_up_s:.1f} s", flush=True)
    results = {}

    def keep(label: str, r: dict[str, Any]) -> None:
        r["sha256"] = hashlib.sha256(r.pop("text").encode()).hexdigest()
        results[label] = {k: (round(v, 2) if isinstance(v, float) else v) for k, v in r.items()}
        trees = f" (trees {r['trees_s']:.1f} s)" if "trees_s" in r else ""
        print(f"  {label}: {r['wall_s']:.1f} s{trees}  {r['sha256'][:16]}", flush=True)

    for label, run in runs.items():
        print(f"{label} ...", flush=True)
        stop_fork_server()  # an earlier pool's server: its CPU is not this run's
        cpu_before = cpu_s()
        r = run()
        command = r.pop("command", None)
        r.setdefault("cpu_s", cpu_s() - cpu_before)
        keep(label, r)
        if command is not None:
            keep(command_label, command)
    return {
        "warm_up_s": round(warm_up_s, 2),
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


def _row(label: str, r: dict[str, Any], serial: dict[str, Any]) -> str:
    start = r.get("cluster_start_s")
    if r.get("external"):
        extra = f" (cluster start {start:.1f} s before, not included)"
    else:
        extra = f" (incl. cluster start {start:.1f} s)" if start is not None else ""
    trees = r.get("trees_s")
    tree_cell = f"{trees:.1f}" if trees is not None else "-"
    tree_gain = f"{serial['trees_s'] / trees:.2f}x" if trees else "-"
    peaks = r.get("worker_peak_mb")
    peak_cell = " / ".join(str(m) for m in peaks) if peaks else "-"
    return (
        f"| {label} | {r['wall_s']:.1f}{extra} | {tree_cell} | {r['cpu_s']:.1f} | "
        f"{r['cpu_s'] / r['wall_s']:.2f} | {serial['wall_s'] / r['wall_s']:.2f}x | "
        f"{tree_gain} | {peak_cell} | `{r['sha256'][:16]}` |"
    )


def markdown(report: dict[str, Any], command: str) -> str:
    runs = list(report["runs"].items())
    serial = runs[0][1]
    load = report["loadavg_1min_before_after"]
    lines = [
        "# Engines: one block, four engines",
        "",
        f"World `{report['world']}`: {report['trees']} trees ({report['trees_with_apples']} "
        f"with apples), {report['apples']} apples; robot `{report['robot']}`, fleet "
        f"{report['fleet']}; {report['workers']} workers; {report['cores']} cores, shared with "
        f"other jobs (1-min load average {load[0]} before, {load[1]} after). Code: "
        f"{report['code']}. Warm-up before the timed runs (numba kernels compiled into the "
        "snapshot's cache by two-tree plans in this process and in a pool): "
        f"{report['warm_up_s']:.1f} s.",
        "",
        "| engine | wall time (s) | per-tree stage (s) | CPU (s) | cores used (CPU / wall) "
        "| speed-up, wall | speed-up, per-tree stage | worker peak MB | plan.json sha256 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [_row(label, r, serial) for label, r in runs]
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
        "The 127.0.0.1 cluster rows run against a `dask scheduler` and `dask worker`",
        "processes (one thread each, no nanny) that the benchmark starts on random free",
        "ports and stops afterwards: first `DaskEngine('tcp://127.0.0.1:PORT')` from the",
        "benchmark's process (cold workers: they import orchard on their first tree, as",
        "pool workers do; the cluster's start is not in its wall time, as with any",
        "existing cluster), then the `orchard plan WORLD --engine dask --scheduler",
        "tcp://127.0.0.1:PORT --out DIR` command on the same, now warm, workers: its wall",
        "time is the whole command (its own start, the plan, writing the plan folder with",
        "its pictures; its plan.json, unlike the in-memory plans, records the obstacle",
        "file's sha256, which is checked and left out of its digest here). Their CPU is",
        "the benchmark's or the command's plus the workers'",
        "(read from /proc). Worker peak memory: the pool's largest worker (resident set",
        "sampled from /proc every 50 ms; `getrusage`'s children figure would count the",
        "parent's pages at fork), the cluster workers' VmHWM read before they are stopped.",
        "",
        "Earlier versions of this table showed the pool superlinear (2.62x on 2 cores): the",
        "serial run came first on a fresh snapshot without a numba cache and paid ~9 s of",
        "kernel compilation; the pool's workers then loaded the kernels it had cached. The",
        "warm-up now compiles them before any timed run, as any installed orchard has them",
        "cached after its first plan.",
        "",
        "```",
        command,
        "```",
        "",
    ]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default="fruiting-wall-block")
    ap.add_argument("--rows", type=int)
    ap.add_argument("--trees", type=int, help="positions per row")
    ap.add_argument("--robot", default="ur5-lift")
    ap.add_argument("--fleet", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--working-tree", action="store_true", help="measure unsnapshotted files")
    ap.add_argument(
        "--no-cluster", dest="cluster", action="store_false", help="skip the 127.0.0.1 cluster"
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="orchard-bench-") as tmp:
        code = "working tree" if args.working_tree else f"commit {snapshot_head(Path(tmp))[:12]}"
        work = Path(tmp) / "work"
        work.mkdir()
        report = {**measure(args, work), "code": code}
    command = "python benchmarks/engines.py " + " ".join(sys.argv[1:])
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "engines.json").write_text(
        json.dumps({**report, "command": command}, indent=2) + "\n", encoding="utf-8"
    )
    (RESULTS / "engines.md").write_text(markdown(report, command), encoding="utf-8")
    print(f"identical: {report['identical_plan_json']}; wrote {RESULTS / 'engines.md'}")
    return 0 if report["identical_plan_json"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
