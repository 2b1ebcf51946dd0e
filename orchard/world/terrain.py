"""Where a world's ground is: from its wood, from a file of ground points, or flat.

``ground`` in a world file (``--ground`` on the command line) says which:

- ``"auto"`` (the default): the ground the wood shows (:func:`wood_ground_points`)
  when it rises or falls more than ``FOLLOW_SPAN_M`` across the world (a block or a
  row on a slope), else flat at ``z = 0``. Every procedural world, and every scan whose
  trees stand on level ground, stays flat, so its plan is the same as before.
- ``"wood"``: the ground the wood shows, however little it slopes.
- ``"flat"``: ``z = 0`` everywhere.

A ``[ground]`` table in the world file (``--ground-csv`` on the command line) gives
surveyed ground points instead: x, y, z in its units, its ``ground_z`` subtracted as
from the trees' files.

The wood shows the ground at each tree's base (the foot of its trunk: its lowest
wood) or, along a row of its own longer than ``LONG_TREE_M`` (a hedge given whole),
at the lowest wood of each ``BIN_M`` of its length, without the metres whose lowest
wood stands more than ``BUMP_M`` above the lower outline of the points within
``BUMP_WINDOW_M`` (a wire between posts, a branch where no post stands). A point is
never put higher than ``APPLE_CLEAR_M`` under the lowest apple near it, so a scan
whose trunk was cut away above the ground does not lift its ground over its apples.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from orchard.errors import InputError
from orchard.world.ground import FLAT, Ground
from orchard.world.loaders import (
    MAX_BELOW_GROUND_M,
    MAX_GROUND_Z_M,
    MAX_LOWEST_APPLE_M,
    MAX_SPAN_M,
    csv_rows,
)
from orchard.world.tree import Tree, World
from orchard.world.units import unit_factor

MODES = ("auto", "wood", "flat")
FOLLOW_SPAN_M = 0.5
LONG_TREE_M = 4.0
BIN_M = 1.0
BUMP_M = 0.2
BUMP_WINDOW_M = 5.0
APPLE_CLEAR_M = 0.3
MAX_GROUND_SPAN_M = 200.0  # no orchard block rises 200 m from end to end


def _wood_points(tree: Tree) -> np.ndarray:
    """The lowest points of the tree's wood: mesh vertices and capsules' bottoms."""
    parts = [tree.wood_vertices]
    if len(tree.branch_p0):
        r = tree.branch_radius_m.reshape(-1, 1) * np.array([[0.0, 0.0, 1.0]])
        parts += [tree.branch_p0 - r, tree.branch_p1 - r]
    parts = [p for p in parts if len(p)]
    return np.vstack(parts) if parts else np.zeros((0, 3))


def _lower_outline(t: np.ndarray, z: np.ndarray, i: int) -> float:
    """The lower convex outline at ``t[i]`` of the points ``(t, z)``: the lowest chord
    between a point on each side of it, or its own height."""
    best = float(z[i])
    left, right = np.flatnonzero(t < t[i]), np.flatnonzero(t > t[i])
    if len(left) and len(right):
        a, b = left[:, None], right[None, :]
        w = (t[i] - t[a]) / (t[b] - t[a])
        best = min(best, float(((1.0 - w) * z[a] + w * z[b]).min()))
    return best


def _profile(tree: Tree, wood: np.ndarray) -> np.ndarray:
    """Ground points along a long tree: each metre's lowest wood, bumps dropped."""
    xy = wood[:, :2]
    centre = xy.mean(axis=0)
    _, _, vt = np.linalg.svd(xy - centre, full_matrices=False)
    along = (xy - centre) @ vt[0]
    if float(np.ptp(along)) <= LONG_TREE_M:
        return np.zeros((0, 3))
    which = np.floor((along - along.min()) / BIN_M).astype(np.int64)
    order = np.lexsort((wood[:, 2], which))
    first = order[np.r_[True, which[order][1:] != which[order][:-1]]]
    t, z = along[first], wood[first, 2]
    keep = []
    for i in range(len(t)):
        near = np.flatnonzero(np.abs(t - t[i]) <= BUMP_WINDOW_M)
        if z[i] <= _lower_outline(t[near], z[near], int(np.searchsorted(near, i))) + BUMP_M:
            keep.append(i)
    pts = wood[first[keep]].copy()
    if tree.n_apples:
        a_along = (tree.apple_xyz[:, :2] - centre) @ vt[0]
        for k, p in enumerate(pts):
            near = np.abs(a_along - t[keep[k]]) <= BIN_M
            if near.any():
                p[2] = min(p[2], float(tree.apple_xyz[near, 2].min()) - APPLE_CLEAR_M)
    return pts


def rows_of_one(world: World) -> set[str]:
    """Ids of the trees that are a row of their own (hedges given whole)."""
    if world.tree_spacing_m > 0:
        return set()
    return {r.tree_ids[0] for r in world.rows if len(r.tree_ids) == 1}


def wood_ground_points(trees: Sequence[Tree], hedges: Collection[str] = ()) -> np.ndarray:
    """Ground points the wood shows (see the module docstring): each tree's base, or
    along the trees of ``hedges`` (ids of rows of their own) their profile."""
    out = []
    for tree in trees:
        wood = _wood_points(tree)
        if len(wood) == 0:
            continue  # apples only: the file says nothing about the ground
        profile = _profile(tree, wood) if tree.id in hedges else np.zeros((0, 3))
        if len(profile):  # a long hedge: its base is one end's foot, the profile all of it
            out.append(profile)
            continue
        base = np.array(tree.base_xyz, dtype=np.float64)
        if tree.n_apples:
            base[2] = min(base[2], float(tree.apple_xyz[:, 2].min()) - APPLE_CLEAR_M)
        out.append(base.reshape(1, 3))
    return np.vstack(out) if out else np.zeros((0, 3))


def ground_of(world: World, mode: str = "auto") -> Ground:
    """The ground of ``mode`` (see :data:`MODES`) for the world's trees."""
    if mode not in MODES:
        raise InputError(f"ground must be one of {', '.join(MODES)}, got {mode!r}")
    if mode == "flat":
        return FLAT
    pts = wood_ground_points(world.trees, rows_of_one(world))
    if len(pts) == 0:
        return FLAT
    if mode == "auto" and float(np.ptp(pts[:, 2])) <= FOLLOW_SPAN_M:
        return FLAT
    return Ground(pts, "wood")


def load_ground_csv(path: str | Path, units: str = "m", ground_z: float = 0.0) -> Ground:
    """Surveyed ground points from a CSV (x, y, z; header optional; ``ground_z``, in
    ``units``, subtracted), checked finite and plausible."""
    path = Path(path)
    factor = unit_factor(units, path)
    data = csv_rows(path, "ground points") * factor
    data[:, 2] -= float(ground_z) * factor
    span = np.ptp(data, axis=0)
    if float(max(span[0], span[1])) > MAX_SPAN_M:
        raise InputError(
            f"ground points span {float(max(span[0], span[1])):g} m, more than the "
            f"{MAX_SPAN_M:g} m any orchard spans; are the units right?",
            path,
        )
    if float(span[2]) > MAX_GROUND_SPAN_M or float(np.abs(data[:, 2]).max()) > MAX_GROUND_Z_M:
        raise InputError(
            f"ground heights {float(data[:, 2].min()):g} to {float(data[:, 2].max()):g} m are "
            "not an orchard's; are the units and ground_z right?",
            path,
        )
    return Ground(data, "file")


def check_ground_covers(world: World, source: str | Path | None = None) -> None:
    """Refuse a ground that leaves a tree's lowest apple (measured above the ground
    under it) more than 15 m above it or 0.25 m under it: ground points from another
    place or in other units."""
    if world.ground.is_flat:
        return
    for t in world.trees:
        if t.n_apples == 0:
            continue
        low = float((t.apple_xyz[:, 2] - world.ground.heights_m(t.apple_xyz)).min())
        if not (-MAX_BELOW_GROUND_M <= low <= MAX_LOWEST_APPLE_M):
            raise InputError(
                f"tree {t.id!r}: its lowest apple hangs {low:g} m above the ground given "
                "for it; are the ground points of this place, in these units?",
                source,
            )


def with_ground(
    world: World,
    mode: str = "auto",
    ground: Ground | None = None,
    source: str | Path | None = None,
) -> World:
    """``world`` with its ground: ``ground`` when given (points from a file), else the
    ground of ``mode`` estimated from its trees. ``source``: the file a refusal names
    (default: the world's)."""
    chosen = ground if ground is not None else ground_of(world, mode)
    out = replace(world, ground=chosen)
    check_ground_covers(out, source or world.source or None)
    return out
