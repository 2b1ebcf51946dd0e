"""Work units: the pieces of work a fleet splits, one per tree side (or per zone)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from orchard.errors import InputError
from orchard.fleet.layout import AisleLayout


@dataclass(frozen=True)
class WorkUnit:
    """Work done with the base parked at ``(aisle, x_m)``, taking ``service_s`` seconds.

    ``id`` is stable, e.g. ``t12:south``; ``tree`` names the tree the work belongs
    to (units of one tree never run on two robots at once).
    """

    id: str
    tree: str
    aisle: int
    x_m: float
    service_s: float

    def __post_init__(self) -> None:
        if isinstance(self.aisle, bool) or not isinstance(self.aisle, int | np.integer):
            raise InputError(f"work unit {self.id}: aisle must be an integer, got {self.aisle!r}")
        if not math.isfinite(self.x_m):
            raise InputError(f"work unit {self.id}: x_m must be finite, got {self.x_m!r}")
        if not (math.isfinite(self.service_s) and self.service_s >= 0):
            raise InputError(f"work unit {self.id}: service_s must be >= 0, got {self.service_s!r}")


@dataclass(frozen=True, eq=False)
class UnitArrays:
    """Work units as parallel arrays (internal form used by split and schedule)."""

    aisle: np.ndarray  # (n,) int64
    x_m: np.ndarray  # (n,) float64
    service_s: np.ndarray  # (n,) float64
    tree_code: np.ndarray  # (n,) int64, equal for units of one tree
    xy: np.ndarray  # (n, 2) base positions

    @classmethod
    def of(cls, units: Sequence[WorkUnit], layout: AisleLayout) -> UnitArrays:
        aisle = np.array([u.aisle for u in units], dtype=np.int64)
        x = np.array([u.x_m for u in units], dtype=np.float64)
        layout.check_points(aisle, x, what="work unit")
        counts = Counter(u.id for u in units)
        dup = [i for i, c in counts.items() if c > 1]
        if dup:
            raise InputError(f"work unit ids must be unique, got {dup[0]!r} {counts[dup[0]]} times")
        _, tree_code = np.unique(
            np.array([u.tree for u in units], dtype=object), return_inverse=True
        )
        return cls(
            aisle=aisle,
            x_m=x,
            service_s=np.array([u.service_s for u in units], dtype=np.float64),
            tree_code=np.asarray(tree_code, dtype=np.int64).reshape(-1),
            xy=layout.xy(aisle, x),
        )

    def __len__(self) -> int:
        return len(self.aisle)
