"""The local engine: per-tree work in this process or in a pool of processes.

An engine maps a function over tasks and yields ``(index, result)`` pairs as
results arrive, in any order; the pipeline puts them back in task order, so the
plan never depends on the engine. Workers receive plain arrays (pickled
:class:`~orchard.plan.tasks.TreeTask`) and build their own FCL scenes and OMPL
planners.

Workers are forked from a fork server that imported the module of the mapped
function once (for the planner, the tree stage: numpy, scipy, FCL, numba), so a
pool's workers start in milliseconds instead of each importing it for most of a
second; where the platform has no fork server they are spawned. Either way they
inherit nothing of this process but ``sys.path``.

Ctrl-C is the parent's alone: workers start with SIGINT blocked (held
in the parent meanwhile, so an early Ctrl-C is not lost but raised as soon as
the workers exist) and ignore it from their initializer on, so a worker still
importing never prints a traceback. On an interrupt or any error the parent
cancels what is queued and terminates its workers. Workers also exit when the parent dies
(Linux parent-death signal, plus a check that the parent still runs; the fork
server exits with its parent, and its workers with it).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import select
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from typing import Any, Protocol

_PR_SET_PDEATHSIG = 1
#: Seconds between checks that the pool's process still runs, where Linux has no pidfd.
PARENT_POLL_S = 1.0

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


def _parent_gone(parent_pid: int) -> bool:
    """True when the process that made the pool no longer runs."""
    if os.getppid() == parent_pid:
        return False
    try:
        os.kill(parent_pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # the pid now belongs to another user's process
        return True
    return False


def _exit_when_gone(parent_pid: int) -> None:
    """Block until the pool's process ends, then end this one (a watcher thread's body):
    with a pid file descriptor where Linux has them, else by polling."""
    try:
        fd = os.pidfd_open(parent_pid)
    except (AttributeError, OSError):
        while not _parent_gone(parent_pid):
            time.sleep(PARENT_POLL_S)
    else:
        select.select([fd], [], [])
    os._exit(1)


def _die_with_parent(parent_pid: int) -> None:
    """End this worker when the pool's process ends. A spawned worker is its child: Linux
    sends it SIGKILL then (parent-death signal). A worker forked by the fork server is the
    server's child, and the server outlives the pool's process while any worker runs (each
    holds the server's liveness pipe), so a daemon thread watches the pool's process."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if _parent_gone(parent_pid):
        os._exit(1)
    if os.getppid() != parent_pid:
        threading.Thread(
            target=_exit_when_gone, args=(parent_pid,), name="orchard-parent", daemon=True
        ).start()


def _worker_start(parent_pid: int) -> None:
    """Pool worker initializer: Ctrl-C is the parent's; die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent_pid)


@contextlib.contextmanager
def _children_ignore_sigint() -> Iterator[None]:
    """Processes started inside start with SIGINT blocked (a child inherits its parent's
    signal mask across fork and exec); a pool worker's initializer then ignores it, which
    also drops one that came meanwhile. The parent's own Ctrl-C is held (blocked in this
    thread) and raised when the block ends.

    Only the mask changes, never the process-wide handler: setting SIGINT to SIG_IGN here
    would drop a Ctrl-C that arrives meanwhile, because a signal sent to the process goes
    to any thread that does not block it (threads started by libraries while SIGINT was
    not blocked), and an ignored signal is discarded there (the run then ended with exit
    code 0, about one time in eight under load)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel queued work and end the workers now (they hold no state worth keeping)."""
    processes = list(getattr(pool, "_processes", {}).values())  # no public API for this
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(timeout=5)


def pool_context(preload: str) -> multiprocessing.context.BaseContext:
    """The fork server, importing module ``preload`` once before it forks any worker,
    where the platform has one, else spawn. The fork server is multiprocessing's, one
    per process and kept for later pools; its preload list is fixed when it first
    starts (a later pool's workers import what else they need themselves)."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        # a script's own functions: its __main__ is re-imported by each worker anyway;
        # first of all the server stops answering Ctrl-C (orchard._fork_quiet)
        first = ["orchard._fork_quiet"]
        context.set_forkserver_preload(first if preload == "__main__" else [*first, preload])
        return context
    return multiprocessing.get_context("spawn")


def start_fork_server(preload: str) -> None:
    """Start now the fork server that pools preloading module ``preload`` fork their
    workers from (see :func:`pool_context`): it imports ``preload`` in the background
    while this process goes on with other work, so that the first pool made later
    starts its workers at once instead of waiting for that import. A Ctrl-C meanwhile is
    held in this thread and raised after; the server itself ignores SIGINT from its
    first preload on (``orchard._fork_quiet``). Nothing happens where there is no fork
    server or when multiprocessing's fork server is already running."""
    context = pool_context(preload)
    if context.get_start_method() != "forkserver":
        return
    from multiprocessing import forkserver

    with _children_ignore_sigint():
        forkserver.ensure_running()


def _module_of(fn: Callable[[Any], Any]) -> str:
    """The module a worker imports to run ``fn`` (a ``functools.partial``'s function's)."""
    inner = getattr(fn, "func", fn)
    return str(getattr(inner, "__module__", None) or "__main__")


def new_pool(preload: str, workers: int = 1) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes, forked from a fork server preloading module
    ``preload`` (see :func:`pool_context`); Ctrl-C is the parent's and the workers die
    with it. :func:`pool_map` runs on one; ``orchard.output`` uses one beside its own
    work. End it with ``shutdown``, or :func:`stop_pool` on an error."""
    with _children_ignore_sigint():
        return ProcessPoolExecutor(
            max_workers=workers,
            mp_context=pool_context(preload),
            initializer=_worker_start,
            initargs=(os.getpid(),),
        )


def submit(pool: ProcessPoolExecutor, fn: Callable[..., Any], *args: Any) -> Any:
    """``pool.submit(fn, *args)``, with SIGINT held while a worker may be started."""
    with _children_ignore_sigint():
        return pool.submit(fn, *args)


def pool_map(fn: Callable[[Any], Any], tasks: Sequence[Any], workers: int) -> Running:
    """Tasks in a pool of ``workers`` fresh processes, forked from a fork server that
    imported ``fn``'s module (see :func:`pool_context`): every task is handed out
    before this returns, so the caller may do other work while the workers run."""
    pool = new_pool(_module_of(fn), workers)
    try:
        with _children_ignore_sigint():
            futures = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
    except BaseException:
        stop_pool(pool)
        raise
    return Running(pool, futures)


class Running:
    """``(task index, result)`` of tasks already handed to a pool, as each finishes.
    The pool ends with the last result; an error, :meth:`close` or dropping the
    iterator before then stops it (queued tasks cancelled, workers ended)."""

    handed_out = True  # every task is with the workers (``orchard.validate`` relies on it)

    def __init__(self, pool: ProcessPoolExecutor, futures: dict[Future[Any], int]) -> None:
        self._pool = pool
        self._futures = futures
        self._pending = as_completed(futures)
        self._open = True

    def __iter__(self) -> Running:
        return self

    def __next__(self) -> tuple[int, Any]:
        if not self._open:
            raise StopIteration
        try:
            future = next(self._pending)
            return self._futures[future], future.result()
        except StopIteration:
            self._open = False
            self._pool.shutdown(wait=True)
            raise
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Stop the pool now, unless every result is already back."""
        if self._open:
            self._open = False
            stop_pool(self._pool)

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()


class LocalEngine:
    """This process when ``workers == 1``, else a local process pool."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = default_workers() if workers is None else max(1, int(workers))

    def prepare(self, fn: Callable[[Any], Any]) -> None:
        """Start the fork server for a later call with ``fn`` now, while the caller
        still makes the tasks (:func:`start_fork_server`); nothing for one worker."""
        if self.workers > 1:
            start_fork_server(_module_of(fn))

    def __call__(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        if self.workers <= 1 or len(tasks) <= 1:
            return serial_map(fn, tasks)
        return pool_map(fn, tasks, min(self.workers, len(tasks)))
