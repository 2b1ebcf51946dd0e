"""Planner parameters: one validated, frozen dataclass that also loads from TOML."""

from __future__ import annotations

import math
import numbers
import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from orchard.errors import InputError

ZONING_METHODS = ("cover", "hopp")

_KIND_NAMES = {"float": "a number", "int": "an integer", "str": "a string"}


def _checked(name: str, annotation: str, value: Any) -> Any:
    """``value`` as the field's type (an int is a float, a bool is no number), or InputError."""
    kinds = [k.strip() for k in str(annotation).split("|")]
    if value is None and "None" in kinds:
        return None
    kind = kinds[0]
    if kind == "float" and isinstance(value, numbers.Real) and not _is_bool(value):
        return float(value)
    if kind == "int" and isinstance(value, numbers.Integral) and not _is_bool(value):
        return int(value)
    if kind == "str" and isinstance(value, str):
        return value
    if kind not in _KIND_NAMES:
        return value
    raise InputError(f"{name} must be {_KIND_NAMES[kind]}, got {value!r}")


def _is_bool(value: Any) -> bool:
    return isinstance(value, bool)  # numpy's bool_ is no numbers.Real either


@dataclass(frozen=True)
class PlanParams:
    """How to plan. ``beta_m = None`` means the robot's own ``2 * reach_m``.

    Budgets are counted in work (validity checks, iterations), never in wall
    time, so that the same seed gives the same plan on any machine.
    ``tour_effort``: kicks of the iterated 3-opt of every apple tour and zone tour
    (``effort=`` of :func:`orchard.tours.tour_of_points` / ``lazy_tour``); tours of
    at most ``orchard.tours.EXACT_MAX_NODES`` nodes are solved exactly and ignore it.
    """

    beta_m: float | None = None
    zoning: str = "cover"
    seed: int = 0
    fleet: int = 1
    ompl_budget_checks: int = 3_000
    ompl_optimize_checks: int = 600
    tour_effort: int = 200
    stem_allowance_m: float = 0.05
    move_margin_m: float = 0.6

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _checked(f.name, str(f.type), getattr(self, f.name)))
        if self.beta_m is not None and not (math.isfinite(self.beta_m) and self.beta_m > 0):
            raise InputError(f"beta_m must be a positive number of metres, got {self.beta_m!r}")
        if self.zoning not in ZONING_METHODS:
            raise InputError(
                f"zoning must be one of {', '.join(ZONING_METHODS)}, got {self.zoning!r}"
            )
        if self.seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.fleet < 1:
            raise InputError(f"fleet must be a positive number of robots, got {self.fleet!r}")
        for name in ("ompl_budget_checks", "ompl_optimize_checks", "tour_effort"):
            value = getattr(self, name)
            if value < 1:
                raise InputError(f"{name} must be a positive integer, got {value!r}")
        for name in ("stem_allowance_m", "move_margin_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise InputError(f"{name} must be >= 0, got {value!r}")

    def with_overrides(self, **changes: Any) -> PlanParams:
        """A copy with the given fields changed; ``None`` values are ignored."""
        return replace(self, **{k: v for k, v in changes.items() if v is not None})

    @classmethod
    def from_toml(cls, path: str | Path) -> PlanParams:
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise InputError("file not found", path) from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise InputError(f"not valid TOML: {exc}", path) from None
        table = data.get("plan", data)
        if not isinstance(table, dict):
            raise InputError(f"[plan] must be a table, got {table!r}", path)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(table) - known)
        if unknown:
            raise InputError(f"unknown plan parameter(s): {', '.join(unknown)}", path)
        try:
            return cls(**table)
        except InputError as exc:
            raise InputError(exc.problem, path) from None
