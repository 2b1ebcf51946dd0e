"""Where the validator's geometry questions run: this process, a local pool, or Dask."""

from __future__ import annotations

from orchard.engine import DaskEngine, Engine, LocalEngine
from orchard.errors import InputError

ENGINES = ("local", "dask")


def validation_engine(
    workers: int | None = None, engine: str = "local", scheduler: str | None = None
) -> Engine | None:
    """The engine for ``orchard validate --workers N [--engine dask] [--scheduler ADDR]``:
    None (this process) for one local worker, the default; a local pool of ``workers``
    processes; or Dask (a local cluster of ``workers`` processes, or the cluster at
    ``scheduler``). :class:`InputError` for a bad combination."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise InputError(f"--workers must be a positive integer, got {workers!r}")
    if engine not in ENGINES:
        raise InputError(f"--engine must be local or dask, got {engine!r}")
    if scheduler is not None and engine != "dask":
        raise InputError(f"--scheduler {scheduler!r} needs --engine dask")
    if engine == "dask":
        return DaskEngine(scheduler, workers=workers)
    if workers is None or workers == 1:
        return None
    return LocalEngine(workers)
