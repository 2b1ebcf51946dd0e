"""Toy tasks for the pool tests (imported by the workers, or by their fork server)."""

from __future__ import annotations

import os
import time
from pathlib import Path

IMPORTED_IN = os.getpid()  # the process that ran this module's top level


def where_imported(_: object) -> tuple[int, int, int]:
    """(the pid that imported this module, this worker's parent's pid, its own pid)."""
    return IMPORTED_IN, os.getppid(), os.getpid()


def note_pid_then_sleep(folder: str) -> int:
    """Write this worker's pid into ``folder``, then sleep far longer than any test."""
    (Path(folder) / f"{os.getpid()}.pid").write_text(str(os.getppid()))
    time.sleep(600)
    return os.getpid()
