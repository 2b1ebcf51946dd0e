"""Output folders orchard may write: its own (marked) folders, empty ones, or new ones.

A folder orchard writes holds a marker file, ``.orchard-plan``, whose first line
is :data:`MARKER_TAG`. ``--out`` may replace only such a folder (or use an empty
or missing one); anything else is refused before any work starts, touching
nothing. The final write is atomic: the files go into a hidden temporary
sibling folder (``.NAME.orchard-tmp-PID-XXXX``, marked too) that replaces the
output folder in one rename. Temporary folders left by a killed run are removed
by the next write to the same output folder, but only folders with orchard's
naming, its marker and a dead writer process.
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from orchard.errors import InputError

MARKER = ".orchard-plan"
MARKER_TAG = "orchard-plan-folder/1"
_TAG_FAMILY = "orchard-plan-folder/"
_TMP_KINDS = ("tmp", "old")


def _is_marked(folder: Path) -> bool:
    """True when ``folder`` is a real folder holding orchard's marker file."""
    marker = folder / MARKER
    if folder.is_symlink() or marker.is_symlink() or not marker.is_file():
        return False
    try:
        with marker.open("r", encoding="utf-8") as f:
            first = f.readline(200)
    except (OSError, UnicodeDecodeError):
        return False
    return first.strip().startswith(_TAG_FAMILY)


def write_marker(folder: Path) -> None:
    (folder / MARKER).write_text(MARKER_TAG + "\n", encoding="utf-8")


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_out_dir(out_dir: str | Path) -> Path:
    """The absolute output folder, or :class:`InputError` when orchard must not write it.

    Accepted: a missing folder whose nearest existing parent is a writable
    folder, an empty folder, or a folder holding orchard's marker.
    """
    given = str(out_dir)
    out = Path(os.path.abspath(out_dir))
    here = Path.cwd().resolve()
    if out.resolve() == here or out.resolve() in here.parents:
        raise InputError(f"--out {given!r} is the current folder or one of its parents")
    if out.is_symlink():
        raise InputError(f"--out {given!r} is a symbolic link; give the folder itself")
    if out.exists():
        if not out.is_dir():
            raise InputError(f"--out {given!r} exists and is not a folder")
        if any(out.iterdir()) and not _is_marked(out):
            raise InputError(
                f"--out {given!r} is a folder orchard did not write (no {MARKER} marker) "
                "and is not empty; give a new or empty folder"
            )
        parent = out.parent
    else:
        parent = _nearest_existing(out.parent)
        if not parent.is_dir():
            raise InputError(f"--out {given!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK) or (
        out.exists() and not os.access(out, os.W_OK | os.X_OK)
    ):
        raise InputError(f"--out {given!r}: no permission to write in {str(parent)!r}")
    return out


def _temp_pattern(name: str) -> re.Pattern[str]:
    kinds = "|".join(_TMP_KINDS)
    return re.compile(rf"\.{re.escape(name)}\.orchard-(?:{kinds})-(\d+)-[A-Za-z0-9_]+")


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, but not ours to signal
        return True
    return True


def stale_temp_folders(out_dir: Path) -> list[Path]:
    """Orchard's temporary folders beside ``out_dir`` whose writer process is gone."""
    parent = out_dir.parent
    if not parent.is_dir():
        return []
    pattern = _temp_pattern(out_dir.name)
    stale = []
    for entry in sorted(parent.iterdir()):
        match = pattern.fullmatch(entry.name)
        if match and entry.is_dir() and _is_marked(entry) and not _alive(int(match.group(1))):
            stale.append(entry)
    return stale


def remove_stale_temp_folders(out_dir: Path) -> None:
    for folder in stale_temp_folders(out_dir):
        shutil.rmtree(folder, ignore_errors=True)


def _new_temp(out_dir: Path) -> Path:
    prefix = f".{out_dir.name}.orchard-tmp-{os.getpid()}-"
    folder = Path(tempfile.mkdtemp(prefix=prefix, dir=out_dir.parent))
    write_marker(folder)
    return folder


@dataclass(frozen=True)
class Claim:
    """What :func:`claim_out_dir` created, so that a failed run can take it back."""

    out_dir: Path
    created: tuple[Path, ...]  # folders made, outermost first
    marked: bool  # the marker was written by this claim

    def release(self, keep: tuple[str, ...] = ()) -> None:
        """Remove what the claim created, once the named entries are gone."""
        for name in keep:
            if (self.out_dir / name).exists():
                return
        if self.marked:
            (self.out_dir / MARKER).unlink(missing_ok=True)
        for folder in reversed(self.created):
            try:
                folder.rmdir()
            except OSError:
                return


def claim_out_dir(out_dir: Path) -> Claim:
    """Make ``out_dir`` (checked by :func:`check_out_dir`) an orchard folder now, so that
    work kept in it before the final write (``.trees/``) can be resumed."""
    created = []
    path = out_dir
    while not path.exists():
        created.append(path)
        path = path.parent
    created.reverse()
    for folder in created:
        folder.mkdir()
    marked = not _is_marked(out_dir)
    if marked:
        write_marker(out_dir)
    return Claim(out_dir, tuple(created), marked)


def write_output(
    out_dir: str | Path,
    files: dict[str, Callable[[Path], object]],
    *,
    keep: tuple[str, ...] = (),
    then: Callable[[Path], object] | None = None,
) -> Path:
    """Write an output folder atomically: every file is written into a temporary
    sibling folder that replaces ``out_dir`` only when all writers succeeded.
    ``then`` runs last on the temporary folder (for writers of several files).
    Entries named in ``keep`` that exist in ``out_dir`` are carried over."""
    out = check_out_dir(out_dir)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temp_folders(out)
        tmp = _new_temp(out)
    except OSError as exc:
        raise InputError(f"cannot write output folder: {exc.strerror or exc}", out) from None
    umask = os.umask(0)
    os.umask(umask)
    tmp.chmod(0o777 & ~umask)
    try:
        for name, writer in files.items():
            writer(tmp / name)
        if then is not None:
            then(tmp)
        check_out_dir(out)  # still ours (or empty) right before the swap
        for name in keep:
            if (out / name).exists():
                os.replace(out / name, tmp / name)
        if out.exists() and not any(out.iterdir()):
            out.rmdir()
        if out.exists():  # orchard's own folder: set aside (it carries the marker), then swap
            old = out.with_name(f".{out.name}.orchard-old-{os.getpid()}-{secrets.token_hex(4)}")
            os.replace(out, old)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise InputError(f"cannot write output folder: {exc.strerror or exc}", out) from None
        raise
    return out
