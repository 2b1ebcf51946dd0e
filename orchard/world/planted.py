"""A block of given trees (scanned, each from its own files) arranged into rows.

A single given tree shaped like a row (a digitised hedge: :func:`row_like`) is a row
of its own (:func:`row_of_one`), so that it is worked from its two aisles like any
row, not from all around like a free-standing tree; one holding several such rows (a
scan of a block in one file) is cut into them (:func:`rows_in`) and planted as a
block of one tree per row. :func:`given_tree_world` decides.

Each tree says which row it stands in. Rows run along x, as everywhere in orchard:
a row's line is ``y = row0 + r * spacing``, with the spacing the median gap between
the rows' median base y, and the tree spacing the median gap between neighbours'
base x along a row (a gap of two or more spacings is a missing tree). Refused, with
the trees named: a row whose trees do not stand on a line along x (one farther than
a quarter of the row spacing from it), rows not evenly spaced (a gap more than 10 %
off the spacing), and two trees of a row closer than 60 % of the tree spacing.

Rows that run at an angle to x (data in map coordinates, a row scanned along y) are
rows of their *row frame*, the world turned about z so that they run along x
(:mod:`orchard.world.frame`): a block whose trees' bases line up at an angle
(:func:`rows_heading_deg`), a tree along its apples' line or across it. The world
then keeps its trees as they were given and its rows in that frame.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from orchard.errors import InputError
from orchard.world.frame import RowFrame, frame_along, in_world
from orchard.world.loaders import base_of
from orchard.world.tree import Row, Tree, World

ROW_LIKE_LENGTH_M = 4.0  # a tree at least this long along x ...
ROW_LIKE_RATIO = 3.0  # ... and this many times longer than wide is a row of its own
DEFAULT_ROW_SPACING_M = 3.5  # its aisles lie half of this either side, unless given
ROW_GAP_M = 1.5  # apples farther apart than this across y, with none between: two rows
ROW_DRIFT_M = 0.25  # a row-shaped tree's line may drift this much across y over its length
OFF_LINE_FRACTION = 0.25  # of the row spacing: farther from the row's line is refused
ROW_GAP_TOLERANCE = 0.10  # rows' gaps may differ from the spacing by this fraction
MIN_GAP_FRACTION = 0.6  # of the tree spacing: closer neighbours are refused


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
    heading = rows_heading_deg(trees)
    if heading is None:
        return _planted_along_x(name, trees, row_spacing_m, headland_m, source)
    frame = frame_along(heading, np.array([t.base_xyz[:2] for _, t in trees]))

    def in_frame() -> World:
        turned = [(r, frame.tree_to_frame(t)) for r, t in trees]
        return in_world(_planted_along_x(name, turned, row_spacing_m, headland_m, source), frame)

    drift = _drift_y(trees)
    straighter = _drift_y(trees, frame) < drift / 2.0  # the turn, not noise, explains it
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


def _drift_y(trees: list[tuple[int, Tree]], frame: RowFrame | None = None) -> float:
    """The most a row drifts across y (of ``frame``, if given): its trees' bases, or for
    a row of one tree shaped like a row (a hedge given whole) the line of its apples."""
    by_row: dict[int, list[Tree]] = {}
    for r, t in trees:
        by_row.setdefault(r, []).append(t)
    turn = 0.0 if frame is None else frame.heading_deg
    drift = 0.0
    for row in by_row.values():
        bases = np.array([t.base_xyz[:2] for t in row])
        ys = bases[:, 1] if frame is None else frame.to_frame(bases)[:, 1]
        drift = max(drift, float(np.ptp(ys)))
        if len(row) == 1 and shaped_like_a_row(row[0]):
            angle, length, _ = apple_line(row[0])
            drift = max(drift, abs(math.sin(math.radians(angle - turn))) * length)
    return drift


def rows_heading_deg(trees: list[tuple[int, Tree]]) -> float | None:
    """The direction of the rows, in degrees from the world's x axis: the principal axis
    of the apples of every row of two trees or more, or of one tree shaped like a row (a
    hedge given whole), each row's centred on its own mean (its trees' bases for a row
    without apples); turned so that the rows' numbers grow across it as y grows in the
    row frame. None when no row says."""
    by_row: dict[int, list[Tree]] = {}
    for r, t in trees:
        by_row.setdefault(r, []).append(t)
    parts = []
    for row in by_row.values():
        if len(row) < 2 and not shaped_like_a_row(row[0]):
            continue
        xy = np.vstack([t.apple_xyz[:, :2] for t in row])
        if len(xy) < 2:
            xy = np.array([t.base_xyz[:2] for t in row], dtype=np.float64)
        parts.append(xy - xy.mean(axis=0))
    if not parts or not np.any(np.vstack(parts)):
        return None
    u = np.linalg.svd(np.vstack(parts), full_matrices=False)[2][0]
    heading = float(np.degrees(np.arctan2(u[1], u[0])))
    across = np.array([-u[1], u[0]])
    order = sorted(by_row)
    if len(order) > 1:
        first, last = (
            float(np.mean([t.base_xyz[:2] for t in by_row[r]], axis=0) @ across)
            for r in (order[0], order[-1])
        )
        if last < first:
            heading += 180.0
    return (heading + 180.0) % 360.0 - 180.0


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
    by_row: dict[int, list[Tree]] = {}
    for r, tree in trees:
        by_row.setdefault(r, []).append(tree)
    indices = sorted(by_row)
    if indices != list(range(len(indices))):
        raise InputError(f"rows must be numbered 0, 1, 2, ... without gaps, got {indices}", source)
    ys = np.array([np.median([t.base_xyz[1] for t in by_row[r]]) for r in indices])
    if row_spacing_m is not None and not (np.isfinite(row_spacing_m) and row_spacing_m > 0):
        raise InputError(f"row_spacing_m must be > 0, got {row_spacing_m!r}", source)
    if len(ys) == 1 and row_spacing_m is None:
        raise InputError("a single row needs row_spacing_m (where its aisles lie)", source)
    spacing = float(row_spacing_m) if row_spacing_m is not None else float(np.median(np.diff(ys)))
    if len(ys) > 1:
        if spacing <= 0:
            raise InputError("rows must be numbered by increasing y (south to north)", source)
        off = np.abs(np.diff(ys) - spacing) > ROW_GAP_TOLERANCE * spacing
        if off.any():
            raise InputError(
                f"rows must be evenly spaced: gaps {np.diff(ys).round(3).tolist()} m "
                f"between the rows' median tree bases",
                source,
            )
    row0 = float(ys[0])
    gaps = []
    for r in indices:
        row_trees = sorted(by_row[r], key=lambda t: float(t.base_xyz[0]))
        x = np.array([t.base_xyz[0] for t in row_trees])
        gaps += np.diff(x).tolist()
        line = row0 + r * spacing
        width = OFF_LINE_FRACTION * spacing
        for t in row_trees:
            if abs(float(t.base_xyz[1]) - line) > width:
                raise InputError(
                    f"tree {t.id!r} stands {abs(float(t.base_xyz[1]) - line):.2f} m from row "
                    f"{r}'s line y = {line:.2f} m",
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
        Row(r, row0 + r * spacing, *ends(r), tree_ids=tuple(t.id for t in by_row[r]))
        for r in indices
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


def apple_line(tree: Tree) -> tuple[float, float, float]:
    """``(angle, length, width)`` of the tree's apples seen from above: the angle in
    degrees (-90 to 90) of their principal axis from the x axis, and their spans along
    it and across it (metres)."""
    xy = tree.apple_xyz[:, :2]
    centred = xy - xy.mean(axis=0)
    if len(xy) < 2 or not np.any(centred):
        return 0.0, 0.0, 0.0
    u = np.linalg.svd(centred, full_matrices=False)[2][0]
    along, across = centred @ u, centred @ np.array([-u[1], u[0]])
    angle = (float(np.degrees(np.arctan2(u[1], u[0]))) + 90.0) % 180.0 - 90.0
    return angle, float(np.ptp(along)), float(np.ptp(across))


def line_is_a_row(length_m: float, width_m: float) -> bool:
    """An :func:`apple_line` of this length and width is shaped like a row, in any
    direction: at least ``ROW_LIKE_LENGTH_M`` long and ``ROW_LIKE_RATIO`` times longer
    than wide."""
    return length_m >= ROW_LIKE_LENGTH_M and length_m >= ROW_LIKE_RATIO * width_m


def line_along_x(angle: float, length_m: float) -> bool:
    """The line drifts across y by at most ``ROW_DRIFT_M`` over its length (a row turned
    from x is not one of orchard's rows: its aisles would cut through it)."""
    return abs(np.sin(np.radians(angle))) * length_m <= ROW_DRIFT_M


def shaped_like_a_row(tree: Tree) -> bool:
    """The tree's apples lie along a line, in any direction (:func:`line_is_a_row`)."""
    return tree.n_apples > 0 and line_is_a_row(*apple_line(tree)[1:])


def row_like(tree: Tree) -> bool:
    """The tree is shaped like a row running along x, as orchard's rows do
    (:func:`line_is_a_row`, :func:`line_along_x`)."""
    if tree.n_apples == 0:
        return False
    angle, length, width = apple_line(tree)
    return line_is_a_row(length, width) and line_along_x(angle, length)


def row_line_y(base_y: float, apple_y: np.ndarray) -> float:
    """Where a row-shaped tree's line runs across y: through its base ``base_y`` (its
    lowest wood, a hedge's posts) when that lies among its apples (between their 10th
    and 90th percentiles across y), else through the apples' median (wood whose lowest
    part is not the row's: a ground plane, a frame beside it)."""
    lo, hi = np.quantile(apple_y, [0.1, 0.9])
    return float(base_y) if lo <= base_y <= hi else float(np.median(apple_y))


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
        base = base_of(vertices, xyz)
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


def gaps_heading_deg(xy: np.ndarray, step_deg: float = 1.0) -> float | None:
    """The direction of the rows in a scan of several (apples seen from above, ``(n,
    2)``): the heading, -90 to 90 degrees, across which the apples leave the widest
    total of empty strips at least ``ROW_GAP_M`` wide (the aisles), searched every
    ``step_deg`` and then to a twentieth of that around the best; then the principal
    axis of the strips' apples, each strip centred on its own mean. None when no
    heading leaves such a strip."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(xy) < 2:
        return None
    xy = xy - xy.mean(axis=0)

    def empty(headings: np.ndarray) -> np.ndarray:
        a = np.radians(headings)
        across = np.sort(xy @ np.vstack([-np.sin(a), np.cos(a)]), axis=0)
        gap = np.diff(across, axis=0)
        return np.where(gap >= ROW_GAP_M, gap, 0.0).sum(axis=0)

    coarse = np.arange(-90.0, 90.0, step_deg)
    score = empty(coarse)
    if score.max() <= 0.0:
        return None
    best = float(coarse[int(np.argmax(score))])
    fine = best + np.arange(-step_deg, step_deg + 1e-9, step_deg / 20.0)
    best = float(fine[int(np.argmax(empty(fine)))])
    # the rows' own direction: the principal axis of the strips' apples, each strip
    # centred on its own mean (the widest gaps only bracket it)
    a = np.radians(best)
    across = xy @ np.array([-np.sin(a), np.cos(a)])
    order = np.argsort(across, kind="stable")
    cut = np.flatnonzero(np.diff(across[order]) >= ROW_GAP_M) + 1
    parts = [xy[i] - xy[i].mean(axis=0) for i in np.split(order, cut) if len(i) > 1]
    u = np.linalg.svd(np.vstack(parts), full_matrices=False)[2][0]
    return (float(np.degrees(np.arctan2(u[1], u[0]))) + 90.0) % 180.0 - 90.0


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
