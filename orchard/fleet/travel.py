"""Base travel on the aisle network: shortest drive paths and their lengths.

Two points on one aisle are joined by the straight stretch of aisle between
them, unless the base must face opposite ways at them (a one-sided arm, see
:func:`orchard.fleet.layout.arm_face`): a base turns only in a headland (it may
drive backwards along an aisle, but not turn round in it), so it drives out to
the nearer headland line and back. Points on different aisles are joined
through the cheaper headland: along the first aisle to the headland line, along
the headland line to the second aisle, along it to the point (turning in the
headland costs nothing). This is the shortest path on the network of aisle
centre lines and headland lines (with the heading as part of the state when
faces are given), so the lengths form a metric (the triangle inequality holds,
which the fleet split relies on).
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
    face_a: np.ndarray | int = 0,
    face_b: np.ndarray | int = 0,
) -> np.ndarray:
    """Shortest drive lengths (m) between aisle points; arguments broadcast like numpy.

    ``face_a``, ``face_b``: the heading the base must have at each point (+1 east,
    -1 west, 0 either); opposite headings on one aisle cost a headland turn."""
    aa, ab = np.asarray(aisle_a), np.asarray(aisle_b)
    xa, xb = np.asarray(x_a, dtype=np.float64), np.asarray(x_b, dtype=np.float64)
    west, east = _via_headlands(layout, xa, xb)
    across = np.minimum(west, east) + layout.aisles_apart_m(aa, ab)
    turn = np.asarray(face_a) * np.asarray(face_b) < 0
    return np.where((aa == ab) & ~turn, np.abs(xa - xb), across)


def _via_headlands(
    layout: AisleLayout, xa: np.ndarray, xb: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Metres along the aisles from ``xa`` out to the west headland line and back in to
    ``xb``, and the same by the east line."""
    west = np.abs(xa - layout.west_x_m) + np.abs(xb - layout.west_x_m)
    east = np.abs(layout.east_x_m - xa) + np.abs(layout.east_x_m - xb)
    return west, east


def headland_x(layout: AisleLayout, x_a: np.ndarray | float, x_b: np.ndarray | float) -> np.ndarray:
    """x of the headland line a drive between two aisles (or turning round) takes from
    ``x_a`` to ``x_b``: the cheaper one, west on ties."""
    xa, xb = np.asarray(x_a, dtype=np.float64), np.asarray(x_b, dtype=np.float64)
    west, east = _via_headlands(layout, xa, xb)
    return np.where(west <= east, layout.west_x_m, layout.east_x_m)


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


def drive_path(
    layout: AisleLayout, a: AislePoint, b: AislePoint, turn: bool = False
) -> tuple[np.ndarray, float]:
    """Waypoints ``(p, 2)`` (x, y) of the shortest drive from ``a`` to ``b`` and its length.

    Same aisle: ``[a, b]``; with ``turn`` (the base must face the other way at ``b``)
    ``a``, the nearer headland point of the aisle, ``b``. Different aisles: ``a``,
    the headland corner on ``a``'s aisle, the headland corner on ``b``'s aisle, ``b``
    (west headland on ties).
    Repeated waypoints are dropped; a zero-length drive has one waypoint.
    """
    layout.check_points(np.array([a.aisle, b.aisle]), np.array([a.x_m, b.x_m]))
    ya, yb = float(layout.aisle_y(a.aisle)), float(layout.aisle_y(b.aisle))
    if a.aisle == b.aisle and not turn:
        pts = [(a.x_m, ya), (b.x_m, yb)]
    else:
        hx = float(headland_x(layout, a.x_m, b.x_m))
        pts = [(a.x_m, ya), (hx, ya), (hx, yb), (b.x_m, yb)]
    kept = [pts[0]] + [p for prev, p in zip(pts, pts[1:], strict=False) if p != prev]
    waypoints = np.array(kept, dtype=np.float64)
    length = float(np.abs(np.diff(waypoints, axis=0)).sum())
    return waypoints, length
