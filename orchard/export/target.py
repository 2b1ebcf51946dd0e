"""Where an export is written: atomically, and never over a file orchard did not write.

A single-file export (``.mcap``, ``.rrd``) is written to a hidden temporary sibling
(``.NAME.orchard-tmp-PID-XXXX``) and renamed over the target only when complete.
An existing target is replaced only when ``ours(path)`` recognises it as an earlier
export of orchard; anything else is refused, touching nothing.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from orchard.errors import InputError


def check_target(path: str | Path, flag: str, suffix: str, ours: Callable[[Path], bool]) -> Path:
    """The absolute target file, or one-line :class:`InputError` naming the fix."""
    out = Path(os.path.abspath(path))
    if out.suffix.lower() != suffix:
        raise InputError(f"{flag} {str(path)!r}: the file name must end in {suffix}")
    if not out.parent.is_dir():
        raise InputError(f"{flag} {str(path)!r}: folder {str(out.parent)!r} does not exist")
    if out.is_symlink() or (out.exists() and not out.is_file()):
        raise InputError(f"{flag} {str(path)!r} exists and is not a plain file")
    if out.exists() and not ours(out):
        raise InputError(
            f"{flag} {str(path)!r} exists and orchard did not write it; give a new file name"
        )
    if not os.access(out.parent, os.W_OK | os.X_OK):
        raise InputError(f"{flag} {str(path)!r}: no permission to write in {str(out.parent)!r}")
    return out


def write_file(out: Path, writer: Callable[[Path], object]) -> Path:
    """Run ``writer`` on a temporary sibling of ``out`` (checked by :func:`check_target`),
    then rename it to ``out``; the temporary file is removed on any failure."""
    fd, name = tempfile.mkstemp(prefix=f".{out.name}.orchard-tmp-{os.getpid()}-", dir=out.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        writer(tmp)
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o666 & ~umask)
        os.replace(tmp, out)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise InputError(f"cannot write: {exc.strerror or exc}", out) from None
        raise
    return out
