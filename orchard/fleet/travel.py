"""Base travel on the aisle network: shortest drive paths and their lengths.

Two points on one aisle are joined by the straight stretch of aisle between
them. Points on different aisles are joined through the cheaper headland: along
the first aisle to the headland line, along the headland line to the second
aisle, along it to the point. This is the shortest path on the network of aisle
centre lines and headland lines, so the lengths form a metric (the triangle
inequality holds, which the fleet split relies on).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from orchard.fleet.layout import AisleLayout, AislePoint, point_arrays


def drive_lengths(
    layout: AisleLayout,
    aisle_a: np.ndarray | int,
    x_a: np.ndarray | float,
    aisle_b: np.ndarray | int,
    x_b: np.ndarray | float,
) -> np.ndarray:
    """Shortest drive lengths (m) between aisle points; arguments broadcast like numpy."""
    aa, ab = np.asarray(aisle_a), np.asarray(aisle_b)
    xa, xb = np.asarray(x_a, dtype=np.float64), np.asarray(x_b, dtype=np.float64)
    west = np.abs(xa - layout.west_x_m) + np.abs(xb - layout.west_x_m)
    east = np.abs(layout.east_x_m - xa) + np.abs(layout.east_x_m - xb)
    across = np.minimum(west, east) + np.abs(aa - ab) * layout.row_spacing_m
    return np.where(aa == ab, np.abs(xa - xb), across)


def drive_length_matrix(
    layout: AisleLayout,
    points: Sequence[AislePoint],
    others: Sequence[AislePoint] | None = None,
) -> np.ndarray:
    """``(len(points), len(others))`` matrix of drive lengths (m); ``others`` defaults
    to ``points``."""
    aa, xa = point_arrays(points)
    ab, xb = (aa, xa) if others is None else point_arrays(others)
    layout.check_points(aa, xa)
    layout.check_points(ab, xb)
    return drive_lengths(layout, aa[:, None], xa[:, None], ab[None, :], xb[None, :])


def drive_path(layout: AisleLayout, a: AislePoint, b: AislePoint) -> tuple[np.ndarray, float]:
    """Waypoints ``(p, 2)`` (x, y) of the shortest drive from ``a`` to ``b`` and its length.

    Same aisle: ``[a, b]``. Different aisles: ``a``, the headland corner on ``a``'s
    aisle, the headland corner on ``b``'s aisle, ``b`` (west headland on ties).
    Repeated waypoints are dropped; a zero-length drive has one waypoint.
    """
    layout.check_points(np.array([a.aisle, b.aisle]), np.array([a.x_m, b.x_m]))
    ya, yb = float(layout.aisle_y(a.aisle)), float(layout.aisle_y(b.aisle))
    if a.aisle == b.aisle:
        pts = [(a.x_m, ya), (b.x_m, yb)]
    else:
        west = abs(a.x_m - layout.west_x_m) + abs(b.x_m - layout.west_x_m)
        east = abs(layout.east_x_m - a.x_m) + abs(layout.east_x_m - b.x_m)
        hx = layout.west_x_m if west <= east else layout.east_x_m
        pts = [(a.x_m, ya), (hx, ya), (hx, yb), (b.x_m, yb)]
    kept = [pts[0]] + [p for prev, p in zip(pts, pts[1:], strict=False) if p != prev]
    waypoints = np.array(kept, dtype=np.float64)
    length = float(np.abs(np.diff(waypoints, axis=0)).sum())
    return waypoints, length
