"""DaskEngine on toy functions: results, ordering, errors, locking, lifecycle."""

from __future__ import annotations

import logging
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import dask
import pytest
from distributed import Client, LocalCluster
from engine_toys import (
    always_die,
    die_once,
    fail_on_three,
    overlap_probe,
    sigint_handler,
    square,
)

from orchard.engine import dask_engine
from orchard.engine.dask_engine import DaskEngine
from orchard.engine.local import LocalEngine
from orchard.errors import OrchardError, PlanningError


@pytest.fixture(scope="module")
def threaded_cluster() -> Iterator[str]:
    """An existing cluster with one worker process of three threads."""
    with LocalCluster(
        n_workers=1, threads_per_worker=3, processes=True, dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


def test_local_cluster_gives_every_result_once() -> None:
    with DaskEngine(workers=2) as engine:
        got = dict(engine(square, list(range(12))))
        assert engine.client is not None
        assert len(engine.client.nthreads()) == 2
        assert set(engine.client.nthreads().values()) == {1}
        # Ctrl-C is the client's: worker processes ignore the terminal's SIGINT
        handlers = engine.client.run(sigint_handler)
        assert set(handlers.values()) == {signal.SIG_IGN}
        again = dict(engine(square, [5, 6]))  # the same cluster serves a second call
    assert engine.client is None
    assert got == dict(LocalEngine(1)(square, list(range(12))))
    assert again == {0: 25, 1: 36}


def test_call_without_with_starts_and_stops_its_own_cluster() -> None:
    engine = DaskEngine(workers=1)
    assert dict(engine(square, [1, 2, 3])) == {0: 1, 1: 4, 2: 9}
    assert engine.client is None


def test_no_tasks_starts_nothing() -> None:
    engine = DaskEngine(workers=1)
    assert list(engine(square, [])) == []
    assert engine.client is None


def test_task_error_propagates_unchanged(threaded_cluster: str) -> None:
    with pytest.raises(PlanningError, match="no plan for task 3"):
        dict(DaskEngine(threaded_cluster)(fail_on_three, list(range(6))))


def test_threads_of_one_worker_never_overlap(threaded_cluster: str) -> None:
    with DaskEngine(threaded_cluster) as engine:
        assert set(engine.client.nthreads().values()) == {3}
        spans = sorted(r for _, r in engine(overlap_probe, list(range(6))))
    assert len({pid for pid, _, _ in spans}) == 1
    for (_, _, end), (_, start, _) in zip(spans, spans[1:], strict=False):
        assert start >= end


def test_existing_cluster_checks_orchard_version(
    threaded_cluster: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(dask_engine, "__version__", "0.0.0-other")
    with pytest.raises(OrchardError, match="same orchard version"):
        DaskEngine(threaded_cluster).__enter__()


def test_unreachable_scheduler_is_one_orchard_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(dask_engine, "CONNECT_TIMEOUT_S", 1)
    with pytest.raises(
        OrchardError, match=r"cannot reach the Dask scheduler at 'tcp://127\.0\.0\.1:9'"
    ):
        list(DaskEngine("tcp://127.0.0.1:9")(square, [1]))


def test_missing_dask_says_how_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(OrchardError, match=r"pip install 'orchard\[dask\]'"):
        list(DaskEngine(workers=1)(square, [1]))


def test_bad_worker_count() -> None:
    with pytest.raises(OrchardError, match="workers must be >= 1, got 0"):
        DaskEngine(workers=0)


def test_client_from_existing_cluster_is_not_shut_down(threaded_cluster: str) -> None:
    assert dict(DaskEngine(threaded_cluster)(square, [2])) == {0: 4}
    with Client(threaded_cluster) as client:  # the cluster still serves others
        assert len(client.nthreads()) == 1


@pytest.fixture(scope="module")
def fragile_cluster() -> Iterator[str]:
    """An existing cluster whose scheduler gives up on a task after one worker death."""
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):  # read at start
        cluster = LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": ":0"},
            silence_logs=logging.CRITICAL,
        )
    with cluster:
        yield cluster.scheduler_address


def test_killed_worker_task_is_submitted_again(fragile_cluster: str, tmp_path: Path) -> None:
    marker = tmp_path / "died"
    assert dict(DaskEngine(fragile_cluster)(die_once, [str(marker)])) == {0: "ok"}
    assert marker.exists()


def test_task_that_keeps_killing_workers_stops_the_run(fragile_cluster: str) -> None:
    with pytest.raises(OrchardError, match=r"task 0 killed 2 round\(s\) of Dask workers"):
        list(DaskEngine(fragile_cluster)(always_die, [0]))


def test_malformed_scheduler_address_is_one_orchard_error() -> None:
    for address in ("nonsense", "foo://host:1"):
        with pytest.raises(OrchardError, match="bad Dask scheduler address"):
            list(DaskEngine(address)(square, [1]))


def test_chunks_hold_a_few_tasks_and_keep_every_worker_busy() -> None:
    assert dask_engine.chunk_size(12, 2) == 1  # small runs: one task per Dask task
    assert dask_engine.chunk_size(118, 2) == dask_engine.MAX_CHUNK
    assert dask_engine.chunk_size(40, 2) == 2  # still 8 chunks per worker
    assert dask_engine.chunk_size(10_000, 1) == dask_engine.MAX_CHUNK


def test_chunked_tasks_give_every_result_once_and_errors_unchanged(
    threaded_cluster: str,
) -> None:
    with DaskEngine(threaded_cluster) as engine:
        got = dict(dask_engine.stream_results(engine.client, square, list(range(11)), chunk=3))
        assert got == {i: i * i for i in range(11)}
        with pytest.raises(PlanningError, match="no plan for task 3"):
            dict(dask_engine.stream_results(engine.client, fail_on_three, list(range(8)), chunk=3))


def test_a_chunk_that_keeps_killing_workers_names_its_tasks(fragile_cluster: str) -> None:
    with (
        DaskEngine(fragile_cluster) as engine,
        pytest.raises(OrchardError, match=r"tasks 0-1 killed 2 round\(s\) of Dask workers"),
    ):
        list(dask_engine.stream_results(engine.client, always_die, [0, 1], chunk=2))


def test_by_default_a_run_goes_to_dask_in_chunks(threaded_cluster: str) -> None:
    """80 tasks on a cluster of one worker process: chunks of ``MAX_CHUNK`` tasks (80 //
    8 chunks per worker would allow 10), each Dask task holding one chunk."""
    with DaskEngine(threaded_cluster) as engine:
        client = engine.client
        submitted: list[int] = []
        submit = client.submit

        def counting(func, fn, tasks, **kwargs):  # type: ignore[no-untyped-def]
            submitted.append(len(tasks))
            return submit(func, fn, tasks, **kwargs)

        client.submit = counting  # type: ignore[method-assign]
        try:
            got = dict(engine(square, list(range(80))))
        finally:
            client.submit = submit  # type: ignore[method-assign]
    assert got == {i: i * i for i in range(80)}
    assert submitted == [dask_engine.MAX_CHUNK] * (80 // dask_engine.MAX_CHUNK)
