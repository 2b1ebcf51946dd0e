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
    to (units of one tree never run on two robots at once). ``shoulder_xy``
    optionally lists the (x, y) of the shoulder positions (zone centres) used
    while doing the unit; when given, two units also conflict when any of these
    points of one is closer than the safety distance to any of the other's.
    ``face`` is the heading the base must have while doing it (+1 east, -1 west, 0
    either: :func:`orchard.fleet.layout.arm_face`). Units are either all faced or
    all free (0).
    """

    id: str
    tree: str
    aisle: int
    x_m: float
    service_s: float
    shoulder_xy: tuple[tuple[float, float], ...] = ()
    face: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.face, bool) or self.face not in (-1, 0, 1):
            raise InputError(f"work unit {self.id}: face must be -1, 0 or 1, got {self.face!r}")
        if isinstance(self.aisle, bool) or not isinstance(self.aisle, int | np.integer):
            raise InputError(f"work unit {self.id}: aisle must be an integer, got {self.aisle!r}")
        if not math.isfinite(self.x_m):
            raise InputError(f"work unit {self.id}: x_m must be finite, got {self.x_m!r}")
        if not (math.isfinite(self.service_s) and self.service_s >= 0):
            raise InputError(f"work unit {self.id}: service_s must be >= 0, got {self.service_s!r}")
        points = np.asarray(self.shoulder_xy, dtype=np.float64)
        if len(self.shoulder_xy) and (points.ndim != 2 or points.shape[1] != 2):
            raise InputError(
                f"work unit {self.id}: shoulder_xy must be (x, y) pairs, got {self.shoulder_xy!r}"
            )
        if not np.isfinite(points).all():
            raise InputError(
                f"work unit {self.id}: shoulder_xy must be finite, got {self.shoulder_xy!r}"
            )


@dataclass(frozen=True, eq=False)
class UnitArrays:
    """Work units as parallel arrays (internal form used by split and schedule)."""

    aisle: np.ndarray  # (n,) int64
    x_m: np.ndarray  # (n,) float64
    service_s: np.ndarray  # (n,) float64
    tree_code: np.ndarray  # (n,) int64, equal for units of one tree
    xy: np.ndarray  # (n, 2) base positions
    shoulder_xy: np.ndarray  # (p, 2) shoulder points of all units
    shoulder_owner: np.ndarray  # (p,) the unit of each shoulder point
    face: np.ndarray  # (n,) int64 heading the base must have: +1 east, -1 west, 0 either

    @classmethod
    def of(cls, units: Sequence[WorkUnit], layout: AisleLayout) -> UnitArrays:
        aisle = np.array([u.aisle for u in units], dtype=np.int64)
        x = np.array([u.x_m for u in units], dtype=np.float64)
        layout.check_points(aisle, x, what="work unit")
        face = np.array([u.face for u in units], dtype=np.int64)
        if (face != 0).any() and (face == 0).any():
            raise InputError("work units must be all faced or all free (face 0), got both")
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
            shoulder_xy=np.array(
                [p for u in units for p in u.shoulder_xy], dtype=np.float64
            ).reshape(-1, 2),
            shoulder_owner=np.array(
                [i for i, u in enumerate(units) for _ in u.shoulder_xy], dtype=np.int64
            ),
            face=face,
        )

    def __len__(self) -> int:
        return len(self.aisle)
