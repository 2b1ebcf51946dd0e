"""Finished trees kept on disk as a run goes, so an interrupted run can resume.

Each tree's plan is a file named after the tree, written atomically (temporary
file, then rename). The file holds two pickles: the task's fingerprint, then
the plan. A stored plan is used again only if its fingerprint (every field of
the tree and its wood, the layout, robot, parameters and the orchard version)
matches the task, so a changed input never resumes from stale work; the plan
itself is unpickled only after its fingerprint matched.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import shutil
import tempfile
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from orchard import __version__
from orchard.plan.results import TreePlan
from orchard.plan.tasks import TreeTask

SUFFIX = ".pkl"


def _feed(h: Any, value: Any) -> None:
    """Hash ``value`` exactly: arrays by dtype, shape and bytes; dataclasses field by field."""
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        h.update(f"array:{a.dtype.str}:{a.shape}:".encode())
        h.update(a.tobytes())
    elif is_dataclass(value) and not isinstance(value, type):
        h.update(f"{type(value).__qualname__}(".encode())
        for f in fields(value):
            h.update(f"{f.name}=".encode())
            _feed(h, getattr(value, f.name))
            h.update(b",")
        h.update(b")")
    elif isinstance(value, tuple | list):
        h.update(f"{type(value).__name__}[{len(value)}](".encode())
        for item in value:
            _feed(h, item)
            h.update(b",")
        h.update(b")")
    else:
        h.update(f"{type(value).__name__}:{value!r};".encode())


def fingerprint(task: TreeTask) -> str:
    """A digest of everything the tree's plan depends on."""
    h = hashlib.sha256()
    h.update(f"orchard {__version__};".encode())
    _feed(h, task)
    return h.hexdigest()


class TreeStore:
    """A folder of finished tree plans; ``loaded`` / ``saved`` count this run's hits."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.loaded = 0
        self.saved = 0

    def clear(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    def _path(self, task: TreeTask) -> Path:
        return self.folder / f"{task.tree.id}{SUFFIX}"

    def stored_ids(self) -> list[str]:
        """Ids of the trees that have a stored plan (fresh or stale), sorted."""
        if not self.folder.is_dir():
            return []
        return sorted(p.name[: -len(SUFFIX)] for p in self.folder.glob(f"[!.]*{SUFFIX}"))

    def load(self, task: TreeTask) -> TreePlan | None:
        """The stored plan of this task's tree, or None when there is none or it is stale."""
        path = self._path(task)
        try:
            with path.open("rb") as f:
                if pickle.load(f) != fingerprint(task):
                    return None
                plan = pickle.load(f)
        except Exception:  # missing, unreadable or written by other code: plan it again
            return None
        if not isinstance(plan, TreePlan):
            return None
        self.loaded += 1
        return plan

    def save(self, task: TreeTask, plan: TreePlan) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{task.tree.id}.", dir=self.folder)
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(fingerprint(task), f, protocol=pickle.HIGHEST_PROTOCOL)
                pickle.dump(plan, f, protocol=pickle.HIGHEST_PROTOCOL)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self._path(task))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        self.saved += 1
