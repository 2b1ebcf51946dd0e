"""The local engine: per-tree work in this process or in a pool of processes.

An engine maps a function over tasks and yields ``(index, result)`` pairs as
results arrive, in any order; the pipeline puts them back in task order, so the
plan never depends on the engine. Workers receive plain arrays (pickled
:class:`~orchard.plan.tasks.TreeTask`) and build their own FCL scenes and OMPL
planners.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Protocol

# (done, total, counters): tasks done so far and running totals such as moves checked
Progress = Callable[[int, int, dict[str, int]], None]


class Engine(Protocol):
    """Runs ``fn`` on every task; yields ``(task index, result)`` as each finishes."""

    def __call__(
        self, fn: Callable[[Any], Any], tasks: Sequence[Any]
    ) -> Iterator[tuple[int, Any]]: ...


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def serial_map(fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
    """Every task in this process, in order."""
    for i, task in enumerate(tasks):
        yield i, fn(task)


def _ignore_interrupts() -> None:
    """Pool workers leave Ctrl-C to the parent, which stops the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def pool_map(
    fn: Callable[[Any], Any], tasks: Sequence[Any], workers: int
) -> Iterator[tuple[int, Any]]:
    """Tasks in a pool of ``workers`` fresh (spawned) processes."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_ignore_interrupts
    ) as pool:
        futures = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
        for future in as_completed(futures):
            yield futures[future], future.result()


class LocalEngine:
    """This process when ``workers == 1``, else a local process pool."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = default_workers() if workers is None else max(1, int(workers))

    def __call__(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        if self.workers <= 1 or len(tasks) <= 1:
            return serial_map(fn, tasks)
        return pool_map(fn, tasks, min(self.workers, len(tasks)))
