"""The fork server's first preload: from here on it ignores Ctrl-C.

multiprocessing's fork server starts with Python's default SIGINT handler and ignores
SIGINT only after it has imported its preload modules (for the planner or the
validator, most of a second). A Ctrl-C pressed meanwhile reaches the whole process
group, so the server printed a ``KeyboardInterrupt`` traceback under the parent's one
line. :func:`orchard.engine.local.pool_context` puts this module first in the preload
list, so the server ignores SIGINT before the long imports; the workers it forks keep
that (and their initializer ignores it too). Ctrl-C stays the parent's alone.

The module acts only when imported by the fork server's preload (it looks for the
server's ``main`` among its callers), never in any other process. It sits at the top
of the package, not in ``orchard.engine``, so that reaching it imports only the light
``orchard`` package (names loaded on first use), not the engines and their imports.
"""

from __future__ import annotations

import signal
import sys
from multiprocessing import forkserver
from types import FrameType


def _in_fork_server_preload() -> bool:
    """This import was made by the fork server's ``main`` (its preload loop)."""
    frame: FrameType | None = sys._getframe(1)
    while frame is not None:
        if frame.f_code is forkserver.main.__code__:
            return True
        frame = frame.f_back
    return False


if _in_fork_server_preload():
    signal.signal(signal.SIGINT, signal.SIG_IGN)
