"""The row frame of a world whose rows do not run along x (a scan in map coordinates).

orchard plans rows along the x axis. A row or block turned from x is planned in its
*row frame*: the world turned about the z axis so that its rows run along x. A point
``q`` of the row frame lies at ``origin_xy + R(heading) q`` in the world (the user's
coordinates), ``R`` the rotation by ``heading_deg`` anticlockwise seen from above;
heights are the same in both.

A :class:`~orchard.world.tree.World` with a frame holds its trees in the world's
coordinates, as they were given, and its rows, aisles and headlands in the row
frame (``Row.y_m`` is a line of the row frame). :func:`row_frame_world` turns its
trees into the row frame for planning; the plan's geometry is turned back before
it is written (:mod:`orchard.plan.world_frame`).

The origin is a whole-metre point near the data, so that the row frame's numbers are
small: a map coordinate goes there and back to the same float (the turn's rounding
error, about 1e-16 of the data's extent, is far below the spacing of floats that
large), and a local one within a few units in the last place.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from orchard.world.ground import Ground
from orchard.world.tree import Tree, World


@dataclass(frozen=True, eq=False)
class RowFrame:
    """Rows run along x here; a point ``q`` of it lies at ``origin_xy + R(heading) q``."""

    heading_deg: float
    origin_xy: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self) -> None:
        origin = np.array(self.origin_xy, dtype=np.float64).reshape(2)
        if not (math.isfinite(self.heading_deg) and np.all(np.isfinite(origin))):
            raise ValueError(f"row frame: heading {self.heading_deg!r}, origin {origin!r}")
        origin.setflags(write=False)
        object.__setattr__(self, "origin_xy", origin)

    def _cos_sin(self) -> tuple[float, float]:
        a = math.radians(self.heading_deg)
        return math.cos(a), math.sin(a)

    def to_frame(self, points: np.ndarray) -> np.ndarray:
        """World points ``(..., 2)`` or ``(..., 3)`` in the row frame."""
        p = np.array(points, dtype=np.float64)
        c, s = self._cos_sin()
        dx, dy = p[..., 0] - self.origin_xy[0], p[..., 1] - self.origin_xy[1]
        p[..., 0], p[..., 1] = c * dx + s * dy, c * dy - s * dx
        return p

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Row-frame points ``(..., 2)`` or ``(..., 3)`` in the world."""
        p = np.array(points, dtype=np.float64)
        c, s = self._cos_sin()
        qx, qy = p[..., 0].copy(), p[..., 1].copy()
        p[..., 0] = self.origin_xy[0] + (c * qx - s * qy)
        p[..., 1] = self.origin_xy[1] + (s * qx + c * qy)
        return p

    def tree_to_frame(self, tree: Tree) -> Tree:
        return _turned(tree, self.to_frame)

    def tree_to_world(self, tree: Tree) -> Tree:
        return _turned(tree, self.to_world)


def _turned(tree: Tree, f: Callable[[np.ndarray], np.ndarray]) -> Tree:
    return replace(
        tree,
        base_xyz=f(tree.base_xyz),
        apple_xyz=f(tree.apple_xyz),
        branch_p0=f(tree.branch_p0),
        branch_p1=f(tree.branch_p1),
        wood_vertices=f(tree.wood_vertices),
    )


def frame_along(heading_deg: float, xy: np.ndarray) -> RowFrame:
    """The row frame whose x axis runs at ``heading_deg`` in the world, its origin the
    whole-metre point nearest the middle of the points ``xy``."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    middle = (xy.min(axis=0) + xy.max(axis=0)) / 2.0 if len(xy) else np.zeros(2)
    return RowFrame(float(heading_deg), np.round(middle))


def row_frame_world(world: World) -> World:
    """``world`` with its trees in its row frame (no frame: the world itself)."""
    if world.frame is None:
        return world
    frame = world.frame
    return replace(
        world,
        trees=tuple(frame.tree_to_frame(t) for t in world.trees),
        frame=None,
        ground=world.ground.mapped(frame.to_frame),
    )


def frame_ground(world: World) -> Ground:
    """The world's ground in its row frame (no frame: as it is)."""
    return world.ground if world.frame is None else world.ground.mapped(world.frame.to_frame)


def in_world(world: World, frame: RowFrame) -> World:
    """A world planned in ``frame`` (its trees in the row frame) as the world the user
    gave: its trees turned back into the world's coordinates, its rows left in
    ``frame``."""
    return replace(
        world,
        trees=tuple(frame.tree_to_world(t) for t in world.trees),
        frame=frame,
        ground=world.ground.mapped(frame.to_world),
    )
