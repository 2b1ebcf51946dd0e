"""The drivable network of an orchard: aisle centre lines joined by two headland lines.

Rows run along x at ``y = row0_y_m + r * row_spacing_m`` (``r = 0..n_rows-1``).
Aisle ``a`` (``a = 0..n_rows``) is the line ``y = row0_y_m + (a - 0.5) * row_spacing_m``:
aisle 0 lies south of the first row, aisle ``n_rows`` north of the last. Rows planted
at uneven gaps (a wider tractor aisle, a row left out) give their aisles' lines
instead (``aisle_ys_m``): half-way between neighbouring rows, and half the row spacing
(the median gap) outside the first and the last row. The rows
occupy ``x_west_m..x_east_m``; the headland lines run north-south at
``x_west_m - headland_m / 2`` and ``x_east_m + headland_m / 2``. A base drives only
on these lines, so it never crosses a tree row.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from orchard.errors import InputError
from orchard.world.tree import World

MIN_ROW_GAP_FRACTION = 0.5  # of the row spacing (the median gap): closer rows are refused


def aisle_lines_m(world: World) -> tuple[float, ...]:
    """The aisles' lines (y, south to north) of a world whose rows stand at uneven gaps
    (:meth:`~orchard.world.tree.World.uneven_row_ys_m`); ``()`` when they are evenly
    spaced (aisle ``a`` then lies at ``row0 + (a - 0.5) * row_spacing_m``). Between rows
    an aisle lies half-way; outside the first and the last row, half the row spacing out."""
    rows = world.uneven_row_ys_m()
    if not rows:
        return ()
    ys, half = np.asarray(rows), float(world.row_spacing_m) / 2.0
    return tuple(float(y) for y in np.r_[ys[0] - half, (ys[1:] + ys[:-1]) / 2.0, ys[-1] + half])


@dataclass(frozen=True)
class AislePoint:
    """A base position: on aisle ``aisle`` at ``x_m`` (between the headland lines).

    As a robot's depot, ``ready_s`` is when the robot may leave it (default 0: at
    once); a continuation plan starts robots where they are, some of them later."""

    aisle: int
    x_m: float
    ready_s: float = 0.0


@dataclass(frozen=True)
class AisleLayout:
    """Aisles and headlands of an orchard block, from plain numbers."""

    n_rows: int
    row0_y_m: float
    row_spacing_m: float
    x_west_m: float
    x_east_m: float
    headland_m: float
    aisle_ys_m: tuple[float, ...] = ()  # rows at uneven gaps: every aisle's line (y)

    def __post_init__(self) -> None:
        if isinstance(self.n_rows, bool) or not isinstance(self.n_rows, int) or self.n_rows < 1:
            raise InputError(f"n_rows must be a positive integer, got {self.n_rows!r}")
        for name in ("row0_y_m", "x_west_m", "x_east_m"):
            if not math.isfinite(getattr(self, name)):
                raise InputError(f"{name} must be finite, got {getattr(self, name)!r}")
        for name in ("row_spacing_m", "headland_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be > 0, got {value!r}")
        if not self.x_east_m >= self.x_west_m:
            raise InputError(
                f"x_east_m must be >= x_west_m, got {self.x_east_m!r} < {self.x_west_m!r}"
            )
        if self.aisle_ys_m:
            ys = np.asarray(self.aisle_ys_m, dtype=np.float64)
            if len(ys) != self.n_rows + 1 or not np.all(np.isfinite(ys)):
                raise InputError(
                    f"aisle_ys_m must hold {self.n_rows + 1} finite numbers, got "
                    f"{list(self.aisle_ys_m)!r}"
                )
            if np.any(np.diff(ys) <= 0):
                raise InputError(f"aisle_ys_m must increase, got {list(self.aisle_ys_m)!r}")

    @classmethod
    def from_world(cls, world: World) -> AisleLayout:
        """The layout of a world's rows (evenly spaced, as orchards are planted)."""
        if not world.rows:
            raise InputError(
                f"world {world.name!r} has no rows, so it has no aisles", world.source or None
            )
        if not world.headland_m > 0:
            raise InputError(
                f"world {world.name!r}: headland_m must be > 0 for robots to change aisles, "
                f"got {world.headland_m!r}",
                world.source or None,
            )
        ys = np.sort(np.array([r.y_m for r in world.rows], dtype=np.float64))
        spacing = float(world.row_spacing_m)
        lines = aisle_lines_m(world)
        if lines and np.any(np.diff(ys) < MIN_ROW_GAP_FRACTION * spacing):
            raise InputError(
                f"world {world.name!r}: rows {np.diff(ys).round(3).tolist()} m apart leave "
                f"a gap under {MIN_ROW_GAP_FRACTION:g} x the {spacing:g} m row spacing",
                world.source or None,
            )
        return cls(
            n_rows=len(ys),
            row0_y_m=float(ys[0]),
            row_spacing_m=spacing,
            x_west_m=min(r.x_start_m for r in world.rows),
            x_east_m=max(r.x_end_m for r in world.rows),
            headland_m=float(world.headland_m),
            aisle_ys_m=lines,
        )

    @property
    def n_aisles(self) -> int:
        return self.n_rows + 1

    @property
    def west_x_m(self) -> float:
        """x of the west headland line."""
        return self.x_west_m - 0.5 * self.headland_m

    @property
    def east_x_m(self) -> float:
        """x of the east headland line."""
        return self.x_east_m + 0.5 * self.headland_m

    def aisle_y(self, aisle: int | np.ndarray) -> np.ndarray:
        """y of aisle centre line(s)."""
        if self.aisle_ys_m:
            return np.asarray(self.aisle_ys_m, dtype=np.float64)[np.asarray(aisle, dtype=np.int64)]
        return self.row0_y_m + (np.asarray(aisle, dtype=np.float64) - 0.5) * self.row_spacing_m

    def aisles_apart_m(self, aisle_a: np.ndarray | int, aisle_b: np.ndarray | int) -> np.ndarray:
        """How far apart (across the rows) aisles ``aisle_a`` and ``aisle_b`` lie."""
        if self.aisle_ys_m:
            return np.abs(self.aisle_y(aisle_a) - self.aisle_y(aisle_b))
        return np.abs(np.asarray(aisle_a) - np.asarray(aisle_b)) * self.row_spacing_m

    def aisle_of_y(self, y_m: float) -> int:
        """The aisle whose centre line is nearest ``y_m``."""
        if self.aisle_ys_m:
            return int(np.argmin(np.abs(np.asarray(self.aisle_ys_m) - float(y_m))))
        return int(round((float(y_m) - self.row0_y_m) / self.row_spacing_m + 0.5))

    @staticmethod
    def side_aisle(row: int, side: str) -> int:
        """The aisle a tree side is served from: ``south`` of row r is aisle r, ``north`` r+1."""
        if side == "south":
            return row
        if side == "north":
            return row + 1
        raise InputError(f"tree side must be 'south' or 'north', got {side!r}")

    def xy(self, aisle: np.ndarray, x_m: np.ndarray) -> np.ndarray:
        """Base positions ``(n, 2)`` of aisle points given as arrays."""
        return np.column_stack([np.asarray(x_m, dtype=np.float64), self.aisle_y(aisle)])

    def check_points(self, aisle: np.ndarray, x_m: np.ndarray, what: str = "point") -> None:
        """Raise :class:`InputError` for points off the aisle network."""
        aisle = np.asarray(aisle)
        x = np.asarray(x_m, dtype=np.float64)
        bad = np.flatnonzero((aisle < 0) | (aisle > self.n_rows))
        if len(bad):
            raise InputError(
                f"{what} {int(bad[0])}: aisle must be in 0..{self.n_rows}, got {aisle[bad[0]]!r}"
            )
        tol = 1e-9 * max(1.0, abs(self.west_x_m), abs(self.east_x_m))
        bad = np.flatnonzero(
            ~np.isfinite(x) | (x < self.west_x_m - tol) | (x > self.east_x_m + tol)
        )
        if len(bad):
            raise InputError(
                f"{what} {int(bad[0])}: x_m must lie between the headland lines "
                f"{self.west_x_m!r}..{self.east_x_m!r}, got {float(x[bad[0]])!r}"
            )


def arm_face(arm_side: str, tree_side: str) -> int:
    """The heading a base must have to work one side of a tree (+1 east, -1 west, 0
    either) with its arm on ``arm_side`` (``left``, ``right`` or ``both``).

    The ``south`` side of a row is worked from the aisle south of it, so the tree is
    on the base's left when it faces east; the ``north`` side, on its left facing west."""
    if arm_side == "both":
        return 0
    if arm_side not in ("left", "right") or tree_side not in ("south", "north"):
        raise InputError(f"arm side {arm_side!r} / tree side {tree_side!r} not known")
    east = (tree_side == "south") == (arm_side == "left")
    return 1 if east else -1


def ready_times(points: Sequence[AislePoint]) -> np.ndarray:
    """``ready_s`` of depots as an array (float64)."""
    ready = np.array([p.ready_s for p in points], dtype=np.float64)
    if not (np.isfinite(ready).all() and (ready >= 0).all()):
        raise InputError(f"depot ready_s must be finite and >= 0, got {ready.tolist()}")
    return ready


def point_arrays(points: Sequence[AislePoint]) -> tuple[np.ndarray, np.ndarray]:
    """Aisles (int64) and x (float64) of aisle points as two arrays."""
    aisle = np.array([p.aisle for p in points], dtype=np.int64)
    return aisle, np.array([p.x_m for p in points], dtype=np.float64)


def fleet_capacity(layout: AisleLayout, safety_distance_m: float) -> int:
    """How many robots the block has room for: per aisle, as many as stand along it
    at the safety distance (``floor(row length / distance) + 1``), and at least the
    two headland ends of every aisle."""
    length = layout.x_east_m - layout.x_west_m
    per_aisle = int(length // safety_distance_m) + 1 if safety_distance_m > 0 else 1 << 20
    return max(2 * layout.n_aisles, per_aisle * layout.n_aisles)


def headland_depots(layout: AisleLayout, m: int) -> tuple[AislePoint, ...]:
    """Start positions for ``m`` robots, spread over the headland ends of the aisles.

    The ``2 * n_aisles`` aisle ends are listed in serpentine order (aisle 0 west,
    aisle 0 east, aisle 1 east, aisle 1 west, aisle 2 west, ...); robot ``k`` gets
    end ``floor(k * 2 * n_aisles / m)``, so robots start evenly along the serpentine
    a fleet split walks. Deterministic; distinct ends for ``m <= 2 * n_aisles``;
    beyond that, robots share ends (they wait in the headland, which the schedule
    does not time: see :mod:`orchard.fleet.schedule`).
    """
    n_ends = 2 * layout.n_aisles
    if isinstance(m, bool) or not isinstance(m, int) or m < 1:
        raise InputError(f"robots must be a positive integer, got {m!r}")
    depots = []
    for k in range(m):
        end = (k * n_ends) // m
        aisle, second = divmod(end, 2)
        west = (aisle % 2 == 0) != bool(second)
        depots.append(AislePoint(aisle, layout.west_x_m if west else layout.east_x_m))
    return tuple(depots)
