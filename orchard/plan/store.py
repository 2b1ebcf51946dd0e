"""Finished trees kept on disk as a run goes, so an interrupted run can resume.

Each tree's plan is a JSON file named after the tree (``t12.json``), written
atomically (temporary file, then rename). It holds data only, never code: the
format tag, the task's fingerprint (a digest of every field of the tree and its
wood, the layout, robot, parameters and the orchard version), the sha256 of the
payload, and the payload, the :class:`TreePlan` encoded field by field (see
``codec``). A stored plan is used again only if the file parses, its
fingerprint matches the task and its payload matches its hash; anything else
is planned again. Nothing is ever unpickled.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from orchard._version import __version__
from orchard.plan.codec import dataclass_family, decode, encode
from orchard.plan.results import TreePlan
from orchard.plan.tasks import TreeTask
from orchard.world.tree import PLAIN_ID

SUFFIX = ".json"
FORMAT = "orchard-tree/1"
MAX_BYTES = 1 << 30  # a stored tree larger than this is not read, only planned again
_FAMILY = dataclass_family(TreePlan)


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
        """The tree's file: its id names it, so an id that is not a plain file name (a
        path separator, a leading dot) never reaches the file system."""
        name = task.tree.id
        if not PLAIN_ID.fullmatch(name):
            raise ValueError(f"tree id {name!r} cannot name a store file")
        return self.folder / f"{name}{SUFFIX}"

    def stored_ids(self) -> list[str]:
        """Ids of the trees that have a stored plan (fresh or stale), sorted."""
        if not self.folder.is_dir():
            return []
        return sorted(p.name[: -len(SUFFIX)] for p in self.folder.glob(f"[!.]*{SUFFIX}"))

    def load(self, task: TreeTask) -> TreePlan | None:
        """The stored plan of this task's tree, or None when there is none, it is stale,
        or it is not a valid store file."""
        path = self._path(task)
        try:
            if path.is_symlink() or not path.is_file() or path.stat().st_size > MAX_BYTES:
                return None
            plan = decode_tree(path.read_bytes(), fingerprint(task))
        except Exception:  # unreadable or not ours: plan it again
            return None
        if plan is None:
            return None
        self.loaded += 1
        return plan

    def save(self, task: TreeTask, plan: TreePlan) -> None:
        data = encode_tree(plan, fingerprint(task))
        self.folder.mkdir(parents=True, exist_ok=True)
        target = self._path(task)
        fd, tmp = tempfile.mkstemp(prefix=f".{task.tree.id}.", dir=self.folder)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        self.saved += 1


def payload_text(payload: Any) -> bytes:
    return json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()


def encode_tree(plan: TreePlan, fingerprint_hex: str) -> bytes:
    """The bytes of a store file for ``plan`` computed from inputs with ``fingerprint_hex``."""
    payload = encode(plan, _FAMILY)
    record = {
        "format": FORMAT,
        "fingerprint": fingerprint_hex,
        "sha256": hashlib.sha256(payload_text(payload)).hexdigest(),
        "payload": payload,
    }
    return json.dumps(record, sort_keys=True).encode() + b"\n"


def decode_tree(data: bytes, fingerprint_hex: str) -> TreePlan | None:
    """The plan in store file ``data`` if it is one for ``fingerprint_hex``, else None."""
    record = json.loads(data.decode("utf-8"))
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        return None
    if record.get("fingerprint") != fingerprint_hex:
        return None
    payload = record.get("payload")
    if record.get("sha256") != hashlib.sha256(payload_text(payload)).hexdigest():
        return None
    plan = decode(payload, _FAMILY)
    return plan if isinstance(plan, TreePlan) else None
