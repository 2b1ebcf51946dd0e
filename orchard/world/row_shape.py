"""What a row looks like, and which way rows run.

A given tree is shaped like a row (a digitised hedge, a whole row scanned as one tree)
when its apples, seen from above, lie along a line at least ``ROW_LIKE_LENGTH_M`` long
and ``ROW_LIKE_RATIO`` times longer than wide (:func:`apple_line`); it runs along x
when that line drifts at most ``ROW_DRIFT_M`` across y. Rows at an angle are planted in
their rows' frame (:mod:`orchard.world.frame`), whose direction comes from the rows'
apples (:func:`rows_heading_deg`) or, for a scan of several rows in one set of apples,
from the empty strips between them (:func:`gaps_heading_deg`).
"""

from __future__ import annotations

import math

import numpy as np

from orchard.world.frame import RowFrame
from orchard.world.tree import Tree

ROW_LIKE_LENGTH_M = 4.0  # a tree at least this long along x ...
ROW_LIKE_RATIO = 3.0  # ... and this many times longer than wide is a row of its own
ROW_GAP_M = 1.5  # apples farther apart than this across y, with none between: two rows
ROW_DRIFT_M = 0.25  # a row-shaped tree's line may drift this much across y over its length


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


def rows_drift_m(trees: list[tuple[int, Tree]], frame: RowFrame | None = None) -> float:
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


def gaps_heading_deg(xy: np.ndarray, step_deg: float = 1.0) -> float | None:
    """The direction of the rows in a scan of several (apples seen from above, ``(n,
    2)``): the heading, -90 to 90 degrees, across which the apples leave the widest
    total of empty strips at least ``ROW_GAP_M`` wide (the aisles), searched every
    ``step_deg`` and then to a twentieth of that around the best; then the principal
    axis of the strips' apples, each strip centred on its own mean. None when no
    heading leaves such a strip, or every strip holds a single apple."""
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
    if not parts:  # every strip holds one apple: no row to take a direction from
        return None
    u = np.linalg.svd(np.vstack(parts), full_matrices=False)[2][0]
    return (float(np.degrees(np.arctan2(u[1], u[0]))) + 90.0) % 180.0 - 90.0
