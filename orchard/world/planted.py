"""A block of given trees (scanned, each from its own files) arranged into rows.

A single given tree that is a row, or holds rows, is planted by
:mod:`orchard.world.given`; what a row looks like is :mod:`orchard.world.row_shape`'s.

Each tree says which row it stands in. Rows run along x, as everywhere in orchard:
a row's line is ``y = row0 + r * spacing``, with the spacing the median gap between
the rows' median base y, and the tree spacing the median gap between neighbours'
base x along a row (a gap of two or more spacings is a missing tree). Rows whose gaps
are all within 10 % of the spacing are put on an even grid, as they were planted;
rows at uneven gaps (a wider tractor aisle, a row left out, two plantings side by
side) keep each its own line (the median base y of its trees), their aisles half-way
between them and half the spacing outside the first and last row. Refused, with
the trees named: a row whose trees do not stand on a line along x (one farther than
a quarter of the row spacing from it), two rows closer than half the spacing (no
aisle between them), and two trees of a row closer than a quarter of the tree
spacing (a tree given twice, two files of one tree). Row numbers are labels: rows
numbered from 1, or with a number left out, are put in their order and numbered 0, 1,
2, ... Closer neighbours than the spacing are
common in real rows (a replanted tree, an irregular planting) and are planted as
given: each tree is worked from its own cell, the spacing wide, which may overlap its
neighbour's.

Rows that run at an angle to x (data in map coordinates, a row scanned along y) are
rows of their *row frame*, the world turned about z so that they run along x
(:mod:`orchard.world.frame`; their direction from
:func:`orchard.world.row_shape.rows_heading_deg`). The world then keeps its trees as
they were given and its rows in that frame.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from orchard.errors import InputError
from orchard.world.frame import frame_along, in_world
from orchard.world.row_shape import ROW_DRIFT_M, rows_drift_m, rows_heading_deg
from orchard.world.tree import Row, Tree, World

OFF_LINE_FRACTION = 0.25  # of the row spacing: farther from the row's line is refused
ROW_GAP_TOLERANCE = 0.10  # rows whose gaps all differ less from the spacing are even
MIN_ROW_GAP_FRACTION = 0.5  # of the row spacing: closer rows leave no aisle and are refused
GIVEN_SPACING_TOLERANCE = 0.05  # a given row_spacing_m may differ from the measured by this
MIN_GAP_FRACTION = 0.25  # of the tree spacing: closer neighbours are refused
SAME_APPLE_M = 0.01  # apples of two trees with centres this close are one apple


def planted_world(
    name: str,
    trees: list[tuple[int, Tree]],
    row_spacing_m: float | None = None,
    headland_m: float = 5.0,
    source: str = "",
) -> World:
    """A world of ``(row index, tree)`` pairs (see the module docstring).
    ``row_spacing_m``: the rows' spacing, needed for a single row (its aisles lie half
    of it either side); with several rows, the rows' gaps are checked against it.

    Rows that run at an angle to x (a block in map coordinates) are planted in their
    row frame (:func:`rows_heading_deg`, :mod:`orchard.world.frame`): the world keeps the
    trees where they were given and its rows in that frame. That frame is tried first
    when a row drifts more than ``ROW_DRIFT_M`` across y and less than half as much in
    the frame (the turn, not the trees' scatter, explains the drift), the rows as given
    first otherwise, each the other's fallback; a block refused both ways is refused
    for the reason met first."""
    check_shared_apples([t for _, t in trees], source)
    heading = rows_heading_deg(trees)
    if heading is None:
        return _planted_along_x(name, trees, row_spacing_m, headland_m, source)
    frame = frame_along(heading, np.array([t.base_xyz[:2] for _, t in trees]))

    def in_frame() -> World:
        turned = [(r, frame.tree_to_frame(t)) for r, t in trees]
        return in_world(_planted_along_x(name, turned, row_spacing_m, headland_m, source), frame)

    drift = rows_drift_m(trees)
    straighter = rows_drift_m(trees, frame) < drift / 2.0  # the turn, not noise, explains it
    if drift <= ROW_DRIFT_M or not straighter:  # the rows as given, the frame if refused
        try:
            return _planted_along_x(name, trees, row_spacing_m, headland_m, source)
        except InputError as along_x:
            try:
                return in_frame()
            except InputError:
                raise along_x from None
    try:  # the rows drift across y: their frame, the rows as given if refused there
        return in_frame()
    except InputError as there:
        try:
            return _planted_along_x(name, trees, row_spacing_m, headland_m, source)
        except InputError:
            raise InputError(
                f"in the rows' frame ({heading:.1f} degrees from the x axis, coordinates "
                f"about ({frame.origin_xy[0]:g}, {frame.origin_xy[1]:g})): {there.problem}",
                source,
            ) from None


def check_shared_apples(trees: list[Tree], source: str = "") -> None:
    """Refuse an apple given in two trees' files (centres closer than
    ``SAME_APPLE_M``; segmented scans overlap at their seams): it would be planned, and
    picked, twice."""
    if not trees:
        return
    xyz = np.vstack([t.apple_xyz for t in trees])
    owner = np.concatenate([np.full(t.n_apples, k, dtype=np.int64) for k, t in enumerate(trees)])
    pairs = cKDTree(xyz).query_pairs(SAME_APPLE_M, output_type="ndarray") if len(xyz) else []
    shared = [(int(i), int(j)) for i, j in pairs if owner[i] != owner[j]]
    if not shared:
        return
    i, j = min(shared)
    starts = np.cumsum([0] + [t.n_apples for t in trees])
    a, b = trees[owner[i]], trees[owner[j]]
    where = ", ".join(f"{v:.3f}" for v in xyz[i])
    raise InputError(
        f"apple {a.apple_ids()[i - starts[owner[i]]]!r} of tree {a.id!r} and apple "
        f"{b.apple_ids()[j - starts[owner[j]]]!r} of tree {b.id!r} are one apple (centres "
        f"within {SAME_APPLE_M * 100:g} cm, at ({where}) m); {len(shared)} apple(s) appear "
        f"in two trees' files: give each apple to one tree",
        source,
    )


def _planted_along_x(
    name: str,
    trees: list[tuple[int, Tree]],
    row_spacing_m: float | None,
    headland_m: float,
    source: str,
) -> World:
    """:func:`planted_world` with rows along x."""
    ids = [t.id for _, t in trees]
    repeated = sorted({i for i in ids if ids.count(i) > 1})
    if repeated:
        raise InputError(f"tree id(s) {', '.join(map(repr, repeated))} given twice", source)
    # rows are labels: numbered from 1, or with a row left out, they are put in their
    # order and numbered 0, 1, 2, ... (their order must follow y, checked below)
    order = {label: k for k, label in enumerate(sorted({r for r, _ in trees}))}
    by_row: dict[int, list[Tree]] = {}
    for r, tree in trees:
        by_row.setdefault(order[r], []).append(tree)
    indices = sorted(by_row)
    ys = np.array([np.median([t.base_xyz[1] for t in by_row[r]]) for r in indices])
    if row_spacing_m is not None and not (np.isfinite(row_spacing_m) and row_spacing_m > 0):
        raise InputError(f"row_spacing_m must be > 0, got {row_spacing_m!r}", source)
    if len(ys) == 1 and row_spacing_m is None:
        raise InputError("a single row needs row_spacing_m (where its aisles lie)", source)
    spacing = float(row_spacing_m) if row_spacing_m is not None else float(np.median(np.diff(ys)))
    if len(ys) > 1:
        if spacing <= 0:
            raise InputError("rows must be numbered by increasing y (south to north)", source)
        measured = float(np.median(np.diff(ys)))
        if (
            row_spacing_m is not None
            and abs(measured - spacing) > GIVEN_SPACING_TOLERANCE * spacing
        ):
            raise InputError(
                f"row_spacing_m is {spacing:g} m, but the rows' median tree bases stand "
                f"{measured:.3f} m apart (gaps {np.diff(ys).round(3).tolist()} m)",
                source,
            )
        if np.any(np.diff(ys) <= 0):
            raise InputError(
                f"rows must be numbered by increasing y (south to north): their median tree "
                f"bases stand at y = {ys.round(3).tolist()} m",
                source,
            )
        narrow = np.flatnonzero(np.diff(ys) < MIN_ROW_GAP_FRACTION * spacing)
        if len(narrow):
            r = int(narrow[0])
            raise InputError(
                f"rows {indices[r]} and {indices[r + 1]} stand {ys[r + 1] - ys[r]:.2f} m apart "
                f"(their median tree bases), less than {MIN_ROW_GAP_FRACTION:g} x the "
                f"{spacing:.2f} m row spacing: no aisle between them (gaps "
                f"{np.diff(ys).round(3).tolist()} m)",
                source,
            )
    # evenly spaced rows (every gap within ROW_GAP_TOLERANCE of the spacing) are put on
    # an even grid, as they were planted; others keep their own lines
    even = len(ys) < 2 or bool(np.all(np.abs(np.diff(ys) - spacing) <= ROW_GAP_TOLERANCE * spacing))
    row0 = float(ys[0])

    def line_of(r: int) -> float:
        return row0 + r * spacing if even else float(ys[r])

    gaps = []
    for r in indices:
        row_trees = sorted(by_row[r], key=lambda t: float(t.base_xyz[0]))
        x = np.array([t.base_xyz[0] for t in row_trees])
        gaps += np.diff(x).tolist()
        line = line_of(r)
        width = OFF_LINE_FRACTION * spacing
        for t in row_trees:
            if abs(float(t.base_xyz[1]) - line) > width:
                raise InputError(
                    f"tree {t.id!r} stands {abs(float(t.base_xyz[1]) - line):.2f} m from row "
                    f"{r}'s line y = {line:.2f} m, more than {OFF_LINE_FRACTION:g} x the "
                    f"{spacing:.2f} m row spacing ({width:.2f} m): rows must be straight",
                    source,
                )
        by_row[r] = row_trees
    tree_spacing = float(np.median(gaps)) if gaps else 0.0
    for r in indices:
        row_trees = by_row[r]
        for a, b in zip(row_trees, row_trees[1:], strict=False):
            gap = float(b.base_xyz[0] - a.base_xyz[0])
            if gap < MIN_GAP_FRACTION * tree_spacing:
                raise InputError(
                    f"trees {a.id!r} and {b.id!r} of row {r} stand {gap:.2f} m apart, closer "
                    f"than {MIN_GAP_FRACTION:g} x the {tree_spacing:.2f} m tree spacing",
                    source,
                )

    def ends(r: int) -> tuple[float, float]:
        """A row's ends: its first and last trees' bases; with no tree spacing (a tree
        per row: hedges given whole) the ends of its tree, which is its whole length."""
        first, last = by_row[r][0], by_row[r][-1]
        if tree_spacing > 0:
            return float(first.base_xyz[0]), float(last.base_xyz[0])
        box = first.bounds()
        return float(box[0, 0]), float(box[1, 0])

    rows = tuple(
        Row(r, line_of(r), *ends(r), tree_ids=tuple(t.id for t in by_row[r])) for r in indices
    )
    placed = tuple(replace(t, row=r) for r in indices for t in by_row[r])
    return World(
        name=name,
        trees=placed,
        rows=rows,
        row_spacing_m=spacing,
        tree_spacing_m=tree_spacing,
        headland_m=headland_m,
        source=source,
    )
