"""Where the built-in catalogs of worlds and robots live.

The TOML files sit in ``worlds/`` and ``robots/`` at the repository root; a
built wheel carries copies under ``orchard/_catalog/``. Installed copies win.
"""

from __future__ import annotations

from pathlib import Path

from orchard.errors import InputError

_PACKAGE_DIR = Path(__file__).resolve().parent


def catalog_dir(kind: str) -> Path:
    """The folder holding the ``kind`` catalog (``"worlds"`` or ``"robots"``)."""
    if kind not in ("worlds", "robots"):
        raise ValueError(f"unknown catalog kind {kind!r}")
    for candidate in (_PACKAGE_DIR / "_catalog" / kind, _PACKAGE_DIR.parent / kind):
        if candidate.is_dir():
            return candidate
    raise InputError(f"the built-in {kind} catalog is missing from this installation")


def catalog_names(kind: str) -> list[str]:
    """Sorted names (file stems) of the TOML files in a catalog."""
    return sorted(p.stem for p in catalog_dir(kind).glob("*.toml"))


def resolve(kind: str, name_or_path: str | Path) -> Path:
    """A catalog name (``demo``) or a path to a TOML file, as a path that exists."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".toml" or "/" in text or path.exists():
        if not path.is_file():
            raise InputError("file not found", path)
        return path
    candidate = catalog_dir(kind) / f"{text}.toml"
    if not candidate.is_file():
        names = ", ".join(catalog_names(kind)) or "none"
        raise InputError(f"no {kind[:-1]} named {text!r} in the catalog (have: {names})")
    return candidate
