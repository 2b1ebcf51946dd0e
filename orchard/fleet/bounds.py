"""Lower bounds on the makespan of any fleet plan: without the safety rules
(:func:`makespan_lower_bound`) and with them (:func:`fleet_lower_bound`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from orchard.fleet.layout import AisleLayout, AislePoint, point_arrays
from orchard.fleet.schedule import Neighbours, conflict_neighbours
from orchard.fleet.travel import drive_lengths
from orchard.fleet.work import UnitArrays, WorkUnit


def nearest_other_m(
    units: UnitArrays, layout: AisleLayout, nearest_depot_m: np.ndarray
) -> np.ndarray:
    """Per unit: drive length from the nearest other unit or depot (m), with the
    headings units require (:func:`orchard.fleet.travel.drive_lengths`)."""
    n = len(units)
    best = np.asarray(nearest_depot_m, dtype=np.float64).copy()
    # Units of one aisle worked with one heading: the neighbours in x order.
    cls = units.aisle * 3 + (units.face + 1)
    order = np.lexsort((units.x_m, cls))
    c, x = cls[order], units.x_m[order]
    same = c[1:] == c[:-1]
    gap = np.where(same, np.diff(x), np.inf)
    near = np.minimum(np.r_[np.inf, gap], np.r_[gap, np.inf])
    best[order] = np.minimum(best[order], near)
    # Other aisles, or the other heading on the same aisle: via a headland, to that
    # class's unit nearest to it.
    w_off = np.abs(units.x_m - layout.west_x_m)
    e_off = np.abs(layout.east_x_m - units.x_m)
    w_min = np.full(3 * layout.n_aisles, np.inf)
    e_min = np.full(3 * layout.n_aisles, np.inf)
    np.minimum.at(w_min, cls, w_off)
    np.minimum.at(e_min, cls, e_off)
    aisles = np.arange(3 * layout.n_aisles) // 3
    via = np.minimum(w_off[:, None] + w_min[None, :], e_off[:, None] + e_min[None, :])
    via = via + layout.aisles_apart_m(units.aisle[:, None], aisles[None, :])
    via[np.arange(n), cls] = np.inf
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


def clique_partition(order: np.ndarray, near: Neighbours) -> list[np.ndarray]:
    """Cliques of the conflict graph covering ``order``'s units, greedily in that order:
    a unit joins the current clique when it conflicts with every member, else it
    starts the next one. Units of one clique are pairwise in conflict."""
    cliques: list[list[int]] = []
    idx, ptr = near.idx, near.ptr.tolist()
    for u in order.tolist():
        if cliques and set(idx[ptr[u] : ptr[u + 1]].tolist()).issuperset(cliques[-1]):
            cliques[-1].append(u)
        else:
            cliques.append([u])
    return [np.array(c, dtype=np.int64) for c in cliques]


def clique_work_bound(work_s: np.ndarray, m: int) -> float:
    """``max_p (W_1 + ... + W_p) / min(p, m)`` for the clique works ``W`` sorted
    descending: at any moment at most one unit of a clique is worked, and at most
    ``m`` units in all, so at most ``min(p, m)`` of the ``p`` largest cliques progress."""
    w = np.sort(np.asarray(work_s, dtype=np.float64))[::-1]
    if not len(w):
        return 0.0
    p = np.arange(1, len(w) + 1)
    return float((np.cumsum(w) / np.minimum(p, m)).max())


@dataclass(frozen=True)
class FleetBound:
    """A certified lower bound on the makespan of any fleet plan, term by term (s).

    ``old_s`` is the bound without the safety rules (:func:`makespan_lower_bound`);
    ``value_s`` the largest term. See docs/fleet.md for the proof of each term.
    """

    work_s: float  # earliest arrival + all work over the robots
    # (old_s holds the drive term: all work + unavoidable drives over the robots)
    one_unit_s: float  # drive to a unit + its work
    tree_s: float  # a tree's sides one after the other
    conflict_s: float  # work of a group over how many of its units can run at once
    old_s: float

    @property
    def value_s(self) -> float:
        return max(self.work_s, self.one_unit_s, self.tree_s, self.conflict_s, self.old_s)


def _groups(units: UnitArrays, row_of_unit: np.ndarray | None) -> list[np.ndarray]:
    """Unit groups for the conflict term, each in x order: all units, each aisle, each row."""
    by_x = np.lexsort((np.arange(len(units)), units.aisle, units.x_m))
    out = [by_x]
    keys = [units.aisle] + ([row_of_unit] if row_of_unit is not None else [])
    for key in keys:
        k = key[by_x]
        for value in np.unique(k):
            out.append(by_x[k == value])
    return out


def fleet_lower_bound(
    units: UnitArrays | Sequence[WorkUnit],
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    drive_speed_m_s: float,
    safety_distance_m: float,
    row_of_unit: np.ndarray | None = None,
) -> FleetBound:
    """The certified bound with the safety rules (see :class:`FleetBound`).

    ``row_of_unit`` (the tree row of each unit, optional) adds the row groups to the
    conflict term."""
    if not isinstance(units, UnitArrays):
        units = UnitArrays.of(units, layout)
    old = makespan_lower_bound(units, depots, layout, drive_speed_m_s)
    n, m = len(units), len(depots)
    if n == 0:
        return FleetBound(0.0, 0.0, 0.0, 0.0, old)
    v = drive_speed_m_s
    s = units.service_s
    d_aisle, d_x = point_arrays(depots)
    to_depot = drive_lengths(layout, units.aisle[:, None], units.x_m[:, None], d_aisle, d_x)
    first_s = to_depot.min(axis=1) / v  # earliest arrival at each unit
    total = float(s.sum())
    work = float(first_s.min()) + total / m
    one_unit = float((s + first_s).max())
    tree_sum = np.zeros(int(units.tree_code.max()) + 1)
    np.add.at(tree_sum, units.tree_code, s)
    tree_first = np.full(len(tree_sum), np.inf)
    np.minimum.at(tree_first, units.tree_code, first_s)
    tree = float((tree_sum + tree_first).max())
    near = conflict_neighbours(units, safety_distance_m)
    conflict = 0.0
    for group in _groups(units, row_of_unit):
        start = float(first_s[group].min())
        works = [float(s[c].sum()) for c in clique_partition(group, near)]
        conflict = max(conflict, start + clique_work_bound(np.array(works), m))
        alone = alone_units(group, near)
        if alone.any():
            rest = group[~alone]
            works = [float(s[c].sum()) for c in clique_partition(rest, near)]
            sequential = float(s[group[alone]].sum())
            conflict = max(conflict, start + sequential + clique_work_bound(np.array(works), m))
    return FleetBound(work, one_unit, tree, conflict, old)


def alone_units(group: np.ndarray, near: Neighbours) -> np.ndarray:
    """Per unit of ``group``: whether it conflicts with every other unit of the group
    (while it is worked, no other unit of the group is)."""
    member = np.zeros(len(near.ptr) - 1, dtype=bool)
    member[group] = True
    position, other = near.rows(group)
    inside = np.bincount(position[member[other]], minlength=len(group))
    return inside == len(group) - 1
