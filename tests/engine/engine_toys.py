"""Picklable toy task functions for the engine tests (imported by the workers)."""

from __future__ import annotations

import os
import signal
import time

from orchard.errors import PlanningError


def square(x: int) -> int:
    return x * x


def fail_on_three(x: int) -> int:
    if x == 3:
        raise PlanningError(f"no plan for task {x}")
    return x


def slow_square(x: int) -> int:
    time.sleep(0.3)
    return x * x


def overlap_probe(x: int) -> tuple[int, float, float]:
    """(pid, start, end) of a short sleep, to see whether two tasks overlapped in a process."""
    start = time.monotonic()
    time.sleep(0.2)
    return os.getpid(), start, time.monotonic()


def die_once(marker: str) -> str:
    """Kill this worker process the first time (``marker`` file absent), then succeed."""
    if not os.path.exists(marker):
        with open(marker, "w") as f:
            f.write("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return "ok"


def always_die(_: object) -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def sigint_handler() -> object:
    return signal.getsignal(signal.SIGINT)
