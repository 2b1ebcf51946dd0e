"""Helpers shared by the paper-table, collision, scaling and farm benchmarks.

Machine facts (load, cores, peak memory, library commit), memory sampled while a
phase runs (this process and its pool workers), CPU time, an engine wrapper
that times every per-tree task where it runs (in a spawned worker too), block
worlds and translated copies of tree plans (for fleet-stage runs at scale), and
writing a result pair (.json, .md) under benchmarks/results/.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from orchard.engine.local import Engine
from orchard.errors import OrchardError
from orchard.plan.results import PlannedMove, SidePlan, TreePlan, TreeStats, ZonePlan
from orchard.plan.tasks import TreeTask
from orchard.world.tree import Row, Tree, World

RESULTS = Path(__file__).resolve().parent / "results"


def _git(*args: str) -> str:
    root = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.rstrip() if out.returncode == 0 else "unknown"


def machine() -> dict[str, Any]:
    """What the numbers were measured on: machine, 1-minute load, library commit."""
    return {
        "machine": platform.machine(),
        "python": platform.python_version(),
        "cores": os.cpu_count(),
        "load_1min": round(os.getloadavg()[0], 2),
        "commit": _git("rev-parse", "--short", "HEAD"),
        "orchard_uncommitted": sorted(
            line[3:] for line in _git("status", "--porcelain", "orchard").splitlines()
        ),
    }


def load_note(start: dict[str, Any], end: dict[str, Any]) -> str:
    """The machine-load caveat every result file carries."""
    return (
        f"Machine: {start['machine']}, Python {start['python']}, {start['cores']} cores shared "
        f"with other jobs; 1-minute load average {start['load_1min']:.1f} at start and "
        f"{end['load_1min']:.1f} at end, so wall times are those of a loaded machine "
        "(compare them with each other, not with other machines). Library: commit "
        f"{start['commit']}"
        + (
            f", with uncommitted changes (other helpers' work) in "
            f"{', '.join(start['orchard_uncommitted'])}"
            if start["orchard_uncommitted"]
            else ""
        )
        + "."
    )


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def peak_children_rss_mb() -> float:
    """Largest peak resident memory of any finished (waited-for) child process."""
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0


def _rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` now, in MB (0 when it is gone)."""
    try:
        with open(f"/proc/{pid}/statm", encoding="ascii") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


def _children(pid: int) -> set[int]:
    """Pids of the live children of ``pid`` (those started by any of its threads)."""
    kids: set[int] = set()
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children", encoding="ascii") as f:
                kids.update(int(k) for k in f.read().split())
    except OSError:
        pass
    return kids


def _descendants(pid: int) -> set[int]:
    """Pids of the live descendants of ``pid``: pool workers are the children of
    multiprocessing's fork server, itself a child of this process."""
    found: set[int] = set()
    todo = [pid]
    while todo:
        for kid in _children(todo.pop()) - found:
            found.add(kid)
            todo.append(kid)
    return found


def stop_fork_server() -> None:
    """Stop multiprocessing's fork server if it runs, and wait for it. The local pool's
    workers are forked by it (``orchard.engine.local.pool_context``); a fresh ``orchard``
    process starts its own, so a timed block starts with none, as that process would,
    and ends with the server and its workers reaped, so their CPU time is in this
    process's ``RUSAGE_CHILDREN``. Uses the standard library's private ``_stop`` (the
    hook its own tests use); a no-op where it is missing."""
    from multiprocessing import forkserver

    server = getattr(forkserver, "_forkserver", None)
    stop = getattr(server, "_stop", None)
    if stop is not None:
        stop()


def _server_cpu_s() -> float:
    """CPU seconds of multiprocessing's fork server if it runs: its own and its reaped
    children's (the pool workers it forked and reaped), read from ``/proc``; 0 when it
    does not run. Uses the standard library's private ``_forkserver_pid``."""
    from multiprocessing import forkserver

    pid = getattr(getattr(forkserver, "_forkserver", None), "_forkserver_pid", None)
    if not pid:
        return 0.0
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    ticks = sum(int(x) for x in fields[11:15])  # utime, stime, cutime, cstime
    return ticks / os.sysconf("SC_CLK_TCK")


class MemorySampler:
    """Peak resident memory of this process and of its descendants (pool workers and
    their fork server) while a block runs: ``with MemorySampler() as m: ...`` then
    ``m.parent_mb``, ``m.worker_mb`` (the largest descendant) and ``m.workers``
    (descendants seen). Samples ``/proc`` every ``interval_s`` on a thread (Linux); a
    peak shorter than that can be missed, so ``parent_mb`` is also at least the RSS at
    entry and exit. By default the block starts and ends with no fork server
    (:func:`stop_fork_server`), so its pool pays its own start, as a fresh ``orchard``
    process would. ``fresh_server=False`` keeps a server already running (a block that
    goes on in the same process, as ``orchard plan`` writes its folder after planning);
    ``end_server=False`` leaves it running for the next block. ``m.cpu_s`` is the
    block's CPU time: this process's, its reaped descendants' and, while the fork
    server runs, the server's with the workers it reaped (read from ``/proc``), so a
    server kept across blocks is counted in the block that used it."""

    def __init__(
        self, interval_s: float = 0.05, *, fresh_server: bool = True, end_server: bool = True
    ) -> None:
        self.interval_s = interval_s
        self.fresh_server = fresh_server
        self.end_server = end_server
        self.parent_mb = 0.0
        self.worker_mb = 0.0
        self.workers: set[int] = set()
        self.cpu_s = 0.0
        self._cpu0 = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _sample(self) -> None:
        me = os.getpid()
        self.parent_mb = max(self.parent_mb, _rss_mb(me))
        for kid in _descendants(me):
            self.workers.add(kid)
            self.worker_mb = max(self.worker_mb, _rss_mb(kid))

    def _run(self) -> None:
        while not self._stop.wait(self.interval_s):
            self._sample()

    def __enter__(self) -> MemorySampler:
        if self.fresh_server:
            stop_fork_server()  # an earlier pool's server: its CPU is not this block's
        self._cpu0 = cpu_s() + _server_cpu_s()
        self._sample()
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        self._sample()
        if self.end_server:
            stop_fork_server()
        self.cpu_s = cpu_s() + _server_cpu_s() - self._cpu0


def cpu_s() -> float:
    """CPU seconds (user + system) of this process and its reaped children so far."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def failed_plan(task: TreeTask, error: str) -> TreePlan:
    """Stand-in for a tree whose planning raised: no zones, every apple unreachable."""
    reason = f"planning failed: {error}"
    lost = tuple((i, reason) for i in range(task.tree.n_apples))
    return TreePlan(task.tree.id, (), (), lost, 0, TreeStats())


def call_timed(fn: Callable[[Any], Any], task: TreeTask) -> tuple[Any, float, str | None]:
    """``fn(task)``, its wall time in seconds, and the error if it raised an OrchardError
    (then the result is :func:`failed_plan`). Module level: pool workers can import it."""
    t0 = time.perf_counter()
    try:
        result, error = fn(task), None
    except OrchardError as exc:
        error = f"{type(exc).__name__}: {exc}"
        result = failed_plan(task, error)
    return result, time.perf_counter() - t0, error


class TimedEngine:
    """Wraps an engine: records every tree task's wall time (measured where it ran) by
    task index, and turns a tree whose planning raises an OrchardError into a
    :func:`failed_plan` recorded in ``errors``, so one bad tree does not end a benchmark."""

    def __init__(self, inner: Engine, label: Callable[[Any], str] | None = None) -> None:
        self.inner = inner
        self.label = label
        self.seconds: dict[int, float] = {}
        self.errors: dict[str, str] = {}

    def __call__(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        self.seconds, self.errors = {}, {}
        for i, (result, seconds, error) in self.inner(partial(call_timed, fn), tasks):
            self.seconds[i] = seconds
            if error is not None:
                self.errors[tasks[i].tree.id] = error
            if self.label is not None:
                note = f" FAILED: {error}" if error else ""
                say(
                    f"  {self.label(tasks[i])}: {seconds:.1f} s "
                    f"({len(self.seconds)}/{len(tasks)}){note}"
                )
            yield i, result


def say(*parts: object) -> None:
    """Progress on stderr, flushed at once."""
    print(*parts, file=sys.stderr, flush=True)


def write_results(stem: str, data: dict[str, Any], markdown: str) -> None:
    """Write benchmarks/results/<stem>.json and <stem>.md."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{stem}.json").write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    (RESULTS / f"{stem}.md").write_text(markdown, encoding="utf-8")
    say(f"wrote {RESULTS / (stem + '.json')} and {RESULTS / (stem + '.md')}")


def rows_world(
    name: str,
    trees: list[Tree],
    rows: int,
    per_row: int,
    row_m: float,
    tree_m: float,
    headland_m: float,
) -> World:
    """A block of ``rows`` rows along x (row i at y = i * row_m, positions j * tree_m)."""
    row_list = [
        Row(i, i * row_m, 0.0, (per_row - 1) * tree_m, tuple(t.id for t in trees if t.row == i))
        for i in range(rows)
    ]
    return World(name, tuple(trees), tuple(row_list), row_m, tree_m, headland_m)


def translated_plan(tp: TreePlan, new_id: str, d: np.ndarray) -> TreePlan:
    """A tree plan moved by ``d`` (3,) and renamed to ``new_id`` (zone and unit ids too)."""
    zones = tuple(
        ZonePlan(f"{new_id}-z{z.id.rsplit('-z', 1)[1]}", z.side, z.center + d, z.picks, z.arm_m)
        for z in tp.zones
    )
    sides = tuple(
        SidePlan(
            f"{new_id}:{s.side}",
            s.side,
            s.access_xyz + d,
            s.zones,
            tuple(PlannedMove(m.path + d, m.length_m, m.status) for m in s.moves),
            s.service_s,
        )
        for s in tp.sides
    )
    return TreePlan(new_id, zones, sides, tp.unreachable, tp.zones_lower_bound, tp.stats)


def translated_tree(t: Tree, new_id: str, d: np.ndarray, row: int) -> Tree:
    """A tree moved by ``d`` (3,), renamed, in row ``row`` (capsule wood only)."""
    return replace(
        t,
        id=new_id,
        base_xyz=t.base_xyz + d,
        apple_xyz=t.apple_xyz + d,
        branch_p0=t.branch_p0 + d,
        branch_p1=t.branch_p1 + d,
        wood_vertices=t.wood_vertices + d,
        row=row,
    )
