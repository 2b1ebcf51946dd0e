"""Trees and worlds: the geometry every later stage reads.

Conventions: metres; the ground is ``z = 0`` unless the world's ``ground`` slopes
(:mod:`orchard.world.ground`); orchard rows run along the x
axis (of the world's row frame, when its rows do not: :mod:`orchard.world.frame`);
a row's trees stand on the line ``y = row.y_m``. Identifiers are stable
strings: tree ``t12``, apple ``t12-a40`` (index into ``apple_xyz``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from orchard.world.ground import FLAT, Ground

if TYPE_CHECKING:
    from orchard.world.frame import RowFrame

_EMPTY3 = np.zeros((0, 3), dtype=np.float64)
#: A tree id names files (the tree store's) and apples (``t12-a40``): letters, digits,
#: ``_``, ``-`` and ``.``, starting with a letter or digit.
PLAIN_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
MAX_ID_CHARS = 64


def _as_points(a: np.ndarray | list, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, 3))
    arr.setflags(write=False)
    return arr


ROW_LINE_TOL_M = 1e-6  # rows this close to even spacing are evenly spaced


@dataclass(frozen=True, eq=False)
class Tree:
    """One tree: wood as capsules and/or a mesh, and its apples.

    Wood is a list of capsules ``(branch_p0[i], branch_p1[i], branch_radius_m[i])``
    (procedural trees: solid primitives) and/or a triangle mesh
    ``(wood_vertices, wood_faces)`` (loaded trees: a surface only).
    """

    id: str
    base_xyz: np.ndarray
    apple_xyz: np.ndarray
    apple_radius_m: np.ndarray
    branch_p0: np.ndarray = field(default_factory=lambda: _EMPTY3.copy())
    branch_p1: np.ndarray = field(default_factory=lambda: _EMPTY3.copy())
    branch_radius_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wood_vertices: np.ndarray = field(default_factory=lambda: _EMPTY3.copy())
    wood_faces: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    form: str = "loaded"
    row: int = -1

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "base_xyz", np.asarray(self.base_xyz, dtype=np.float64).reshape(3))
        set_(self, "apple_xyz", _as_points(self.apple_xyz, "apple_xyz"))
        set_(self, "branch_p0", _as_points(self.branch_p0, "branch_p0"))
        set_(self, "branch_p1", _as_points(self.branch_p1, "branch_p1"))
        set_(self, "wood_vertices", _as_points(self.wood_vertices, "wood_vertices"))
        radius = np.asarray(self.apple_radius_m, dtype=np.float64).reshape(-1)
        if radius.size == 1 and len(self.apple_xyz) != 1:
            radius = np.full(len(self.apple_xyz), float(radius[0]))
        set_(self, "apple_radius_m", radius)
        set_(self, "branch_radius_m", np.asarray(self.branch_radius_m, np.float64).reshape(-1))
        set_(self, "wood_faces", np.asarray(self.wood_faces, dtype=np.int64).reshape(-1, 3))
        for name in ("apple_radius_m", "branch_radius_m", "wood_faces", "base_xyz"):
            getattr(self, name).setflags(write=False)
        if len(self.apple_radius_m) != len(self.apple_xyz):
            raise ValueError(
                f"tree {self.id}: {len(self.apple_radius_m)} apple radii for "
                f"{len(self.apple_xyz)} apples"
            )
        if not (len(self.branch_p0) == len(self.branch_p1) == len(self.branch_radius_m)):
            raise ValueError(f"tree {self.id}: branch arrays differ in length")

    @property
    def n_apples(self) -> int:
        return len(self.apple_xyz)

    @property
    def has_mesh(self) -> bool:
        return len(self.wood_faces) > 0

    def apple_ids(self) -> list[str]:
        return [f"{self.id}-a{i}" for i in range(self.n_apples)]

    def bounds(self) -> np.ndarray:
        """Axis-aligned box ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]`` of wood and apples."""
        parts = [self.apple_xyz, self.wood_vertices, self.base_xyz.reshape(1, 3)]
        if len(self.branch_p0):
            r = self.branch_radius_m.reshape(-1, 1)
            ends = (self.branch_p0, self.branch_p1)
            parts += [e - r for e in ends] + [e + r for e in ends]
        pts = np.vstack([p for p in parts if len(p)])
        return np.array([pts.min(axis=0), pts.max(axis=0)])


@dataclass(frozen=True)
class Row:
    """A planted row along x at ``y = y_m``; trees listed west to east."""

    index: int
    y_m: float
    x_start_m: float
    x_end_m: float
    tree_ids: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class World:
    """Everything the planner needs to know about the place.

    ``rows`` is empty for a single free-standing tree (the HOPP setting).
    Aisles lie half-way between rows and half ``row_spacing_m`` outside the first and
    last row; headlands of width ``headland_m`` lie west of ``x_start_m`` and east of
    ``x_end_m`` of the rows. Rows are usually evenly spaced (``row_spacing_m`` apart);
    a block planted at uneven gaps keeps each row's own line, and ``row_spacing_m`` is
    then its median gap (:meth:`uneven_row_ys_m`).
    """

    name: str
    trees: tuple[Tree, ...]
    rows: tuple[Row, ...] = ()
    row_spacing_m: float = 0.0
    tree_spacing_m: float = 0.0
    headland_m: float = 0.0
    source: str = ""
    # rows not along x: the frame in which they are (see orchard.world.frame); the trees
    # stay in the world's coordinates
    frame: RowFrame | None = None
    # the ground's height (orchard.world.ground): flat at z = 0 unless it slopes; in the
    # world's coordinates, as the trees are
    ground: Ground = FLAT

    @property
    def n_apples(self) -> int:
        return sum(t.n_apples for t in self.trees)

    def uneven_row_ys_m(self) -> tuple[float, ...]:
        """The rows' lines (y, south to north) when they do not stand ``row_spacing_m``
        apart (within ``ROW_LINE_TOL_M``); ``()`` when they do, or for fewer than 2 rows."""
        ys = sorted(float(r.y_m) for r in self.rows)
        gaps = [b - a for a, b in zip(ys, ys[1:], strict=False)]
        if all(abs(g - self.row_spacing_m) <= ROW_LINE_TOL_M for g in gaps):
            return ()
        return tuple(ys)

    def tree(self, tree_id: str) -> Tree:
        for t in self.trees:
            if t.id == tree_id:
                return t
        raise KeyError(tree_id)
