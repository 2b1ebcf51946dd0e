"""Every engine gives the same plan.json bytes; a killed Dask worker loses nothing."""

from __future__ import annotations

import logging
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from distributed import LocalCluster
from engine_reference import Reference

from orchard.engine.dask_engine import DaskEngine
from orchard.engine.local import LocalEngine
from orchard.output import write_plan
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_json
from orchard.validate import validate_plan


def test_local_pool_plan_is_byte_identical(reference: Reference) -> None:
    plan = plan_world(reference.world, reference.robot, reference.params, engine=LocalEngine(2))
    assert plan_json(plan) == reference.text


def test_dask_local_cluster_plan_is_byte_identical(reference: Reference) -> None:
    engine = DaskEngine(workers=2)
    plan = plan_world(reference.world, reference.robot, reference.params, engine=engine)
    assert engine.client is None  # its own cluster is gone after the run
    assert plan_json(plan) == reference.text


def test_killed_worker_still_gives_the_serial_plan(reference: Reference, tmp_path: Path) -> None:
    """The engine's own client is the only one in this process. With a second client
    here, distributed's gather-and-reschedule after the kill sometimes waited on an
    event of another event loop (RuntimeError): 3 failures in 8 runs once the pool's
    workers came from a fork server (a change of timing), none in 6 runs since."""
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": ":0"},
            silence_logs=logging.CRITICAL,
        ) as cluster,
        DaskEngine(cluster.scheduler_address) as engine,
    ):
        client = engine.client
        pids = client.run(os.getpid)
        killed: list[int] = []

        def killing_engine(fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[Any]:
            for item in engine(fn, tasks):
                if not killed:  # after the first result: kill a worker that is busy
                    busy = [w for w, keys in client.processing().items() if keys]
                    victim = pids[busy[0] if busy else next(iter(pids))]
                    os.kill(victim, signal.SIGKILL)
                    killed.append(victim)
                yield item

        plan = plan_world(reference.world, reference.robot, reference.params, engine=killing_engine)
        assert killed and killed[0] not in client.run(os.getpid).values()
    assert plan_json(plan) == reference.text
    out = write_plan(plan, tmp_path / "out")
    assert validate_plan(out) == []
