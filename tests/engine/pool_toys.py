"""Toy tasks for the pool tests (imported by spawned workers)."""

from __future__ import annotations

import os
import time
from pathlib import Path


def note_pid_then_sleep(folder: str) -> int:
    """Write this worker's pid into ``folder``, then sleep far longer than any test."""
    (Path(folder) / f"{os.getpid()}.pid").write_text(str(os.getppid()))
    time.sleep(600)
    return os.getpid()
