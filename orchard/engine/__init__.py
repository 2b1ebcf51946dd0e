"""Engines that run the per-tree work: this process, a local pool, or a Dask cluster.

``DaskEngine`` imports Dask only when it runs (``pip install 'orchard[dask]'``).
"""

from orchard.engine.dask_engine import DaskEngine
from orchard.engine.local import Engine, LocalEngine, Progress, default_workers

__all__ = ["DaskEngine", "Engine", "LocalEngine", "Progress", "default_workers"]
