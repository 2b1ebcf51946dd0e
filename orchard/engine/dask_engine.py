"""The distributed engine: per-tree work on a Dask cluster (local or remote).

``DaskEngine()`` starts a private ``LocalCluster`` of single-threaded worker
processes for the duration of a run; ``DaskEngine("tcp://host:8786")`` sends
the work to an existing cluster. Either way the engine yields ``(index,
result)`` as results arrive and the pipeline restores task order, so the plan
is the same as with the local engine.

Workers receive plain arrays (pickled tasks) and build their own FCL scenes
and OMPL planners. OMPL's random seed is process-wide, so tasks are wrapped to
hold a per-process lock: a worker process with several threads still runs one
tree at a time and plans stay bit-identical. Tasks go to Dask a few at a time
(:func:`chunk_size`: up to :data:`MAX_CHUNK` trees per Dask task while every
worker still gets :data:`CHUNKS_PER_WORKER` of them), which saves Dask's
per-task cost (measured: 118 trees of ``fruiting-wall-block`` on a local
cluster of 2, warm workers, 9.7-9.9 s one tree per task, 8.8-9.1 s four).
Chunks are embedded in the graph (not scattered), so the scheduler can rerun
them when a worker is lost; only a bounded window of chunks is in flight at
once. Dask is an optional extra and is imported only when this engine runs.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from itertools import islice
from types import TracebackType
from typing import Any

from orchard._version import __version__
from orchard.engine.local import default_workers
from orchard.errors import OrchardError

INSTALL_HINT = "pip install 'orchard[dask]'"
#: Worker deaths a task may see on a cluster this engine starts, before it counts as bad.
ALLOWED_FAILURES = 5
#: Fresh submissions of a task after the scheduler gave up on it (KilledWorker).
RESUBMITS = 1
#: Seconds to wait for an existing scheduler to answer.
CONNECT_TIMEOUT_S = 10
#: Most trees in one Dask task.
MAX_CHUNK = 4
#: Fewest Dask tasks per worker (so that the last ones end close together).
CHUNKS_PER_WORKER = 8
#: Logging level for Dask while the engine runs: errors only.
DASK_LOG_LEVEL = logging.ERROR
_DASK_LOGGERS = ("distributed", "bokeh", "tornado")

# One tree at a time per process: OMPL seeding is process-wide (not a Dask object).
_TASK_LOCK = threading.Lock()


@dataclass(frozen=True)
class TaskFailure:
    """An OrchardError raised by a task, returned as a value so that the worker does not
    log it (the client raises it once, as the CLI's one-line error)."""

    error: OrchardError


def _run_locked(fn: Callable[[Any], Any], tasks: list[Any]) -> list[Any]:
    """``fn`` of each task, one after another, holding this process's task lock (runs on
    the workers); a task's OrchardError ends the chunk as its :class:`TaskFailure`."""
    out: list[Any] = []
    with _TASK_LOCK:
        for task in tasks:
            try:
                out.append(fn(task))
            except OrchardError as exc:
                out.append(TaskFailure(exc))
                break
    return out


def dask_setup(worker: Any) -> None:
    """Worker preload of the local cluster: Ctrl-C is the client's to handle.

    The client stops the cluster when interrupted; worker processes that also
    got the terminal's SIGINT would only print tracebacks.
    """
    with contextlib.suppress(ValueError):  # not the main thread: leave it
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _orchard_version() -> str:
    """The orchard version installed where this runs (called on every worker)."""
    return __version__


def _distributed() -> Any:
    """The ``distributed`` module, or an OrchardError saying how to install it."""
    try:
        import distributed
    except ImportError as exc:
        raise OrchardError(
            f"the Dask engine needs the optional Dask extra ({exc}): {INSTALL_HINT}"
        ) from None
    return distributed


@contextlib.contextmanager
def quiet_dask_logs(level: int = DASK_LOG_LEVEL) -> Iterator[None]:
    """Raise Dask's loggers to ``level`` (errors stay visible), restore them afterwards."""
    loggers = [logging.getLogger(name) for name in _DASK_LOGGERS]
    old = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(max(level, lg.getEffectiveLevel()))
    try:
        yield
    finally:
        for lg, lvl in zip(loggers, old, strict=True):
            lg.setLevel(lvl)


class DaskEngine:
    """Runs tasks on a Dask cluster: an existing one at ``scheduler``, else a local one.

    ``workers`` is the number of worker processes of the local cluster (default:
    one per core); with a ``scheduler`` the cluster decides and ``workers`` is
    ignored. Used without ``with``, each call starts and stops its own
    connection (and local cluster); inside ``with`` they live until the block ends.
    """

    def __init__(self, scheduler: str | None = None, *, workers: int | None = None) -> None:
        if workers is not None and int(workers) < 1:
            raise OrchardError(f"workers must be >= 1, got {workers}")
        self.scheduler = scheduler
        self.workers = default_workers() if workers is None else int(workers)
        self._client: Any = None
        self._cluster: Any = None
        self._entered = False

    # -- lifecycle ---------------------------------------------------------------

    def __enter__(self) -> DaskEngine:
        self._open()
        self._entered = True
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._entered = False
        self.close()

    @property
    def client(self) -> Any:
        """The ``distributed.Client`` while the engine is open, else None."""
        return self._client

    def _open(self) -> Any:
        if self._client is not None:
            return self._client
        distributed = _distributed()
        with quiet_dask_logs():
            if self.scheduler is None:
                self._client = self._start_local(distributed)
            else:
                self._client = self._connect(distributed, self.scheduler)
        return self._client

    def _start_local(self, distributed: Any) -> Any:
        import dask

        with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
            self._cluster = distributed.LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # no dashboard, and its HTTP server on a free port, not 8787
                scheduler_kwargs={"dashboard_address": ":0"},
                silence_logs=DASK_LOG_LEVEL,
                preload=[__name__],  # runs dask_setup in every worker process
            )
        try:
            return distributed.Client(self._cluster)
        except BaseException:
            self._cluster.close()
            self._cluster = None
            raise

    def _connect(self, distributed: Any, address: str) -> Any:
        from distributed.comm.addressing import get_address_host_port

        try:  # a malformed address, checked before a Client exists (a failed one lingers)
            get_address_host_port(address)
        except ValueError as exc:
            raise OrchardError(
                f"bad Dask scheduler address {address!r} ({exc}); "
                "give it as tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786"
            ) from None
        try:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            raise OrchardError(
                f"cannot reach the Dask scheduler at {address!r} ({exc}); "
                "start one with `dask scheduler` or fix --scheduler"
            ) from None
        try:
            check_worker_versions(client, address)
        except BaseException:
            client.close()
            raise
        return client

    def close(self) -> None:
        """Disconnect, and stop the local cluster if this engine started one."""
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        with quiet_dask_logs():
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()

    # -- running -----------------------------------------------------------------

    def __call__(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        tasks = list(tasks)
        if not tasks:
            return iter(())
        return self._run(fn, tasks)

    def _run(self, fn: Callable[[Any], Any], tasks: list[Any]) -> Iterator[tuple[int, Any]]:
        owned = not self._entered and self._client is None
        try:
            client = self._open()
            with quiet_dask_logs():
                yield from stream_results(client, fn, tasks)
        finally:
            if owned:
                self.close()


def check_worker_versions(client: Any, address: str) -> None:
    """OrchardError unless every connected worker runs this orchard version."""
    try:
        versions = client.run(_orchard_version)
    except Exception as exc:
        raise OrchardError(
            f"the Dask workers at {address!r} cannot run orchard ({exc}); "
            f"install orchard {__version__} on every worker"
        ) from None
    wrong = sorted(w for w, v in versions.items() if v != __version__)
    if wrong:
        raise OrchardError(
            f"Dask workers {', '.join(wrong)} run orchard {versions[wrong[0]]}, "
            f"this is {__version__}; install the same orchard version on every worker"
        )


def _window(client: Any) -> int:
    """Chunks kept in flight: two per worker process, at least four."""
    return max(4, 2 * len(client.nthreads()))


def chunk_size(n_tasks: int, n_workers: int) -> int:
    """Trees per Dask task: at most :data:`MAX_CHUNK`, and small enough that each worker
    gets at least :data:`CHUNKS_PER_WORKER` chunks (one tree per task for small runs)."""
    return max(1, min(MAX_CHUNK, n_tasks // (CHUNKS_PER_WORKER * max(1, n_workers))))


def _which(indices: list[int]) -> str:
    return f"task {indices[0]}" if len(indices) == 1 else f"tasks {indices[0]}-{indices[-1]}"


def stream_results(
    client: Any, fn: Callable[[Any], Any], tasks: Sequence[Any], chunk: int | None = None
) -> Iterator[tuple[int, Any]]:
    """Submit ``tasks`` to ``client`` in chunks of ``chunk`` (default :func:`chunk_size`),
    a window at a time; yield ``(index, result)``.

    A chunk whose workers kept dying (``KilledWorker``) is submitted again
    ``RESUBMITS`` times under a new key; task errors propagate unchanged.
    Unfinished chunks are cancelled when the caller stops early.
    """
    distributed = _distributed()
    run_id = uuid.uuid4().hex[:12]
    size = chunk or chunk_size(len(tasks), len(client.nthreads()))
    groups = [list(range(i, min(i + size, len(tasks)))) for i in range(0, len(tasks), size)]
    flying: dict[Any, tuple[int, int]] = {}

    def submit(g: int, attempt: int) -> Any:
        key = f"orchard-task-{run_id}-{g}-{attempt}"
        chunk_tasks = [tasks[i] for i in groups[g]]
        future = client.submit(_run_locked, fn, chunk_tasks, key=key, pure=False)
        flying[future] = (g, attempt)
        return future

    todo = iter(range(len(groups)))
    queue = distributed.as_completed([submit(g, 0) for g in islice(todo, _window(client))])
    try:
        for future in queue:
            g, attempt = flying.pop(future)
            try:
                results = future.result()
            except distributed.KilledWorker as exc:
                if attempt >= RESUBMITS:
                    raise OrchardError(
                        f"{_which(groups[g])} killed {attempt + 1} round(s) of Dask workers "
                        f"(crash or out of memory?): {exc}"
                    ) from None
                queue.add(submit(g, attempt + 1))
                continue
            finally:
                future.release()
            for result in results:
                if isinstance(result, TaskFailure):
                    raise result.error
            for j in islice(todo, max(0, _window(client) - len(flying))):
                queue.add(submit(j, 0))
            yield from zip(groups[g], results, strict=True)
    finally:
        if flying:
            client.cancel(list(flying))
