"""A given tree as a world: a row of its own, a block of the rows it holds, or None
(it stands free).

A single given tree shaped like a row (a digitised hedge:
:func:`orchard.world.row_shape.row_like`) is a row of its own (:func:`row_of_one`), so
that it is worked from its two aisles like any row, not from all around like a
free-standing tree; one holding several such rows (a scan of a block in one file) is
cut into them (:func:`rows_in`) and planted as a block of one tree per row
(:func:`orchard.world.planted.planted_world`). :func:`given_tree_world` decides, in
the rows' frame when they do not run along x.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from orchard.errors import InputError
from orchard.world.frame import frame_along, in_world
from orchard.world.loaders import base_of
from orchard.world.planted import planted_world
from orchard.world.row_shape import ROW_GAP_M, apple_line, gaps_heading_deg, row_like, row_line_y
from orchard.world.tree import Row, Tree, World

DEFAULT_ROW_SPACING_M = 3.5  # its aisles lie half of this either side, unless given


def row_of_one(
    name: str,
    tree: Tree,
    row_spacing_m: float | None = None,
    headland_m: float = 5.0,
    source: str = "",
) -> World:
    """``tree`` as the only tree of row 0: the row's line runs along x
    (:func:`row_line_y`), from the tree's west end to its east end
    (wood and apples); its aisles lie ``row_spacing_m / 2`` (default
    ``DEFAULT_ROW_SPACING_M``) either side, and the headlands beyond its ends. The
    world's tree spacing is 0: the tree's cell is the whole row."""
    spacing = DEFAULT_ROW_SPACING_M if row_spacing_m is None else float(row_spacing_m)
    if not (np.isfinite(spacing) and spacing > 0):
        raise InputError(f"row_spacing_m must be > 0, got {row_spacing_m!r}", source)
    if not (np.isfinite(headland_m) and headland_m > 0):
        raise InputError(f"headland_m must be > 0, got {headland_m!r}", source)
    box = tree.bounds()
    x0, x1 = float(box[0, 0]), float(box[1, 0])
    y = row_line_y(float(tree.base_xyz[1]), tree.apple_xyz[:, 1])
    base = np.array([(x0 + x1) / 2.0, y, float(tree.base_xyz[2])])
    planted = replace(tree, base_xyz=base, row=0)
    row = Row(index=0, y_m=float(base[1]), x_start_m=x0, x_end_m=x1, tree_ids=(tree.id,))
    return World(
        name=name,
        trees=(planted,),
        rows=(row,),
        row_spacing_m=spacing,
        tree_spacing_m=0.0,
        headland_m=float(headland_m),
        source=source,
    )


def rows_in(tree: Tree) -> list[Tree] | None:
    """The rows of a tree that holds several (a scan of a block in one file), or None.

    Its apples are cut across y wherever ``ROW_GAP_M`` or more holds none; when there
    are two parts or more and every part is shaped like a row (:func:`row_like`),
    each becomes a tree with the wood nearest it (a triangle goes to the part whose
    middle across y its centroid is nearest), its base from its own lowest wood."""
    if tree.n_apples == 0 or len(tree.branch_p0):
        return None
    y = tree.apple_xyz[:, 1]
    order = np.argsort(y, kind="stable")
    cut = np.flatnonzero(np.diff(y[order]) >= ROW_GAP_M)
    if len(cut) == 0:
        return None
    parts = np.split(order, cut + 1)
    middles = np.array([float(np.median(y[p])) for p in parts])
    centroid_y = (
        tree.wood_vertices[tree.wood_faces].mean(axis=1)[:, 1]
        if len(tree.wood_faces)
        else np.zeros(0)
    )
    owner = np.argmin(np.abs(centroid_y[:, None] - middles[None, :]), axis=1)
    trees = []
    for k, apples in enumerate(parts):
        apples = np.sort(apples)
        faces = tree.wood_faces[owner == k]
        used, local = np.unique(faces, return_inverse=True)
        vertices = tree.wood_vertices[used]
        xyz = tree.apple_xyz[apples]
        base = base_of(vertices, xyz, local.reshape(-1, 3))
        base[1] = row_line_y(base[1], xyz[:, 1])  # (the rows' lines come from the bases)
        part = replace(
            tree,
            id=f"{tree.id}-r{k}",
            base_xyz=base,
            apple_xyz=xyz,
            apple_radius_m=np.asarray(tree.apple_radius_m)[apples],
            wood_vertices=vertices,
            wood_faces=local.reshape(-1, 3).astype(np.int64),
        )
        if not row_like(part):
            return None
        trees.append(part)
    return trees


def given_tree_world(
    name: str,
    tree: Tree,
    row_spacing_m: float | None = None,
    headland_m: float = 5.0,
    source: str = "",
) -> World | None:
    """The world of one given tree when it is a row or holds rows: a block of its rows
    (:func:`rows_in`; ``row_spacing_m``, if given, is checked against theirs), or a row
    of its own (:func:`row_of_one`); None for a tree that stands free.

    A tree that is neither along x is tried in the row frame of its apples' line
    (:func:`apple_line`; a row in map coordinates), then in the frame across it (a
    block of rows wider than long), then in the frame of its aisles
    (:func:`gaps_heading_deg`; a block of rows about as wide as long, whose apples'
    line runs along neither): when it is a row or holds rows there, the world keeps
    the tree where it was given and its rows in that frame
    (:mod:`orchard.world.frame`)."""
    world = _given_along_x(name, tree, row_spacing_m, headland_m, source)
    if world is not None or tree.n_apples < 2:
        return world
    angle = apple_line(tree)[0]
    headings = [angle, angle + 90.0 if angle <= 0.0 else angle - 90.0]
    across_gaps = gaps_heading_deg(tree.apple_xyz[:, :2])
    if across_gaps is not None:
        headings.append(across_gaps)
    for heading in headings:
        frame = frame_along(heading, tree.apple_xyz[:, :2])
        turned = _given_along_x(name, frame.tree_to_frame(tree), row_spacing_m, headland_m, source)
        if turned is not None:
            return in_world(turned, frame)
    return None


def _given_along_x(
    name: str, tree: Tree, row_spacing_m: float | None, headland_m: float, source: str
) -> World | None:
    """:func:`given_tree_world` with rows along x."""
    parts = rows_in(tree)
    if parts is not None:
        return planted_world(
            name, list(enumerate(parts)), row_spacing_m=row_spacing_m, headland_m=headland_m,
            source=source,
        )  # fmt: skip
    if row_like(tree):
        return row_of_one(name, tree, row_spacing_m, headland_m, source=source)
    return None
