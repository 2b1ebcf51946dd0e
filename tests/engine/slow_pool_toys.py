"""A toy task module whose import takes a while (the fork server imports it)."""

from __future__ import annotations

import os
import time

time.sleep(1.5)  # the import the fork server is in while the test sends it SIGINT


def own_pid(_: object) -> int:
    return os.getpid()
