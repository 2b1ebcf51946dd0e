"""Length units accepted in data files and world files."""

from __future__ import annotations

from pathlib import Path

from orchard.errors import InputError

UNITS_M: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001, "ft": 0.3048, "in": 0.0254}


def unit_factor(units: str, source: str | Path | None = None) -> float:
    """Metres per ``units`` (m, cm, mm, ft, in)."""
    factor = UNITS_M.get(units) if isinstance(units, str) else None
    if factor is None:
        raise InputError(f"unknown unit {units!r} (use one of: {', '.join(UNITS_M)})", source)
    return factor
