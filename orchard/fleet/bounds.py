"""A lower bound on the makespan of any fleet plan."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from orchard.fleet.layout import AisleLayout, AislePoint, point_arrays
from orchard.fleet.travel import drive_lengths
from orchard.fleet.work import UnitArrays, WorkUnit


def nearest_other_m(
    units: UnitArrays, layout: AisleLayout, nearest_depot_m: np.ndarray
) -> np.ndarray:
    """Per unit: drive length from the nearest other unit or depot (m)."""
    n = len(units)
    best = np.asarray(nearest_depot_m, dtype=np.float64).copy()
    # Same aisle: the neighbours in x order.
    order = np.lexsort((units.x_m, units.aisle))
    a, x = units.aisle[order], units.x_m[order]
    same = a[1:] == a[:-1]
    gap = np.where(same, np.diff(x), np.inf)
    near = np.minimum(np.r_[np.inf, gap], np.r_[gap, np.inf])
    best[order] = np.minimum(best[order], near)
    # Other aisles: via a headland, to that aisle's unit nearest to it.
    w_off = np.abs(units.x_m - layout.west_x_m)
    e_off = np.abs(layout.east_x_m - units.x_m)
    w_min = np.full(layout.n_aisles, np.inf)
    e_min = np.full(layout.n_aisles, np.inf)
    np.minimum.at(w_min, units.aisle, w_off)
    np.minimum.at(e_min, units.aisle, e_off)
    aisles = np.arange(layout.n_aisles)
    via = np.minimum(w_off[:, None] + w_min[None, :], e_off[:, None] + e_min[None, :])
    via = via + np.abs(units.aisle[:, None] - aisles[None, :]) * layout.row_spacing_m
    via[np.arange(n), units.aisle] = np.inf
    return np.minimum(best, via.min(axis=1))


def makespan_lower_bound(
    units: UnitArrays | Sequence[WorkUnit],
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    drive_speed_m_s: float,
) -> float:
    """``max(S / m, max_u (s_u + d_u / v), (S + sum_u n_u / v) / m)``.

    ``m`` robots start at ``depots`` and drive at ``v``; unit ``u`` takes ``s_u``;
    ``S = sum_u s_u``; ``d_u`` is the drive length from the depot nearest to ``u``;
    ``n_u`` the drive length to ``u`` from the nearest other unit or depot.

    Proof. In any plan every unit is served by exactly one robot, and a robot's
    finish time is at least the sum of its service times plus its drive times
    (waits only add). (1) Summing finish times over the ``m`` robots gives at least
    ``S``, so the largest is at least ``S / m``. (2) The robot serving ``u`` starts
    at some depot and must drive to ``u`` (at least ``d_u``, drive lengths being
    shortest paths) before serving it, so it finishes no earlier than
    ``d_u / v + s_u``. (3) Each unit is reached by one drive, from the robot's
    previous unit or from its depot; that drive is at least ``n_u``. These drives
    are distinct, so the robots drive at least ``sum_u n_u`` in total, and the sum
    of finish times is at least ``S + sum_u n_u / v``; the largest is at least
    ``1/m`` of it. The makespan is at least each of the three terms.
    """
    if not isinstance(units, UnitArrays):
        units = UnitArrays.of(units, layout)
    n, m = len(units), len(depots)
    if n == 0:
        return 0.0
    total = float(units.service_s.sum())
    d_aisle, d_x = point_arrays(depots)
    to_depot = drive_lengths(layout, units.aisle[:, None], units.x_m[:, None], d_aisle, d_x)
    nearest_depot = to_depot.min(axis=1)
    one_unit = float((units.service_s + nearest_depot / drive_speed_m_s).max())
    entering = float(nearest_other_m(units, layout, nearest_depot).sum()) / drive_speed_m_s
    return max(total / m, one_unit, (total + entering) / m)
