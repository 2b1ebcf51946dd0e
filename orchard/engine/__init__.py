"""Engines that run the per-tree work: this process, a local pool, or a Dask cluster."""

from orchard.engine.local import Engine, LocalEngine, Progress, default_workers

__all__ = ["Engine", "LocalEngine", "Progress", "default_workers"]
