"""Progress on long work: a bar on a terminal, plain periodic lines otherwise."""

from __future__ import annotations

import sys
import time
from typing import TextIO

BAR_WIDTH = 30
LINE_EVERY_S = 5.0


class ProgressPrinter:
    """Callable ``(done, total, counters)`` that shows how far the per-tree work has come."""

    def __init__(self, label: str, stream: TextIO | None = None, *, quiet: bool = False) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last = -1e9
        self._start = time.monotonic()

    def __call__(self, done: int, total: int, counters: dict[str, int] | None = None) -> None:
        if self.quiet or total <= 0:
            return
        now = time.monotonic()
        extra = "".join(f", {v} {k}" for k, v in (counters or {}).items())
        if self._tty:
            filled = int(BAR_WIDTH * done / total)
            bar = "#" * filled + "-" * (BAR_WIDTH - filled)
            self.stream.write(f"\r{self.label} [{bar}] {done}/{total}{extra}")
            if done == total:
                self.stream.write("\n")
            self.stream.flush()
        elif done == total or now - self._last >= LINE_EVERY_S:
            self.stream.write(f"{self.label}: {done}/{total}{extra} ({now - self._start:.0f} s)\n")
            self.stream.flush()
            self._last = now

    def note(self, message: str) -> None:
        """One line of status (e.g. the stage that starts now)."""
        if not self.quiet:
            self.stream.write(f"{message}\n")
            self.stream.flush()
