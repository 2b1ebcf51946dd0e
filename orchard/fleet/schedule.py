"""Timelines: when each robot drives, works and waits, with safety waits inserted.

A robot stands at a unit's access point ``(x_m, aisle y)`` from the moment it
arrives until it drives off to its next unit (or, for its last unit, until the
work ends). Two robots must never stand at units closer than the safety
distance, nor at two units of the same tree, at overlapping times. Waits are
taken where the robot already is (before it drives on), so a wait is itself
standing and is checked too. Within the rows a robot's drives and stands also
keep clear of the other robots' drives and stands in the same aisle (an aisle is
one lane: :mod:`orchard.fleet.passing`). Depots and the headlands are not checked:
the headlands are the fleet's manoeuvring space, and after its last unit a robot
is no longer counted (it may leave to a headland; that exit is not timed).

Robots are scheduled one after another in priority order; each keeps the
intervals of the robots before it free. A robot that cannot leave its current
spot in time for a higher-priority robot arriving nearby goes back one step and
arrives at that spot only after the other robot has left. Times only grow, and
beyond the last committed interval nothing blocks, so this always terminates.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from orchard.errors import InputError
from orchard.fleet.layout import AisleLayout, AislePoint, point_arrays, ready_times
from orchard.fleet.passing import (
    Occupancy,
    Stretches,
    first_conflict,
    occupancy,
    route_stretches,
    stand_ranges,
)
from orchard.fleet.route_times import route_times
from orchard.fleet.timeline import Step, Timeline
from orchard.fleet.travel import drive_lengths
from orchard.fleet.work import UnitArrays, WorkUnit


@dataclass(frozen=True, eq=False)
class Neighbours:
    """Conflicting unit pairs as compressed rows: ``idx[ptr[u]:ptr[u + 1]]`` for unit ``u``."""

    ptr: np.ndarray
    idx: np.ndarray
    safety_distance_m: float = 0.0  # the distance they were found with (drives use it too)

    def rows(self, units: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All neighbours of ``units``: ``(position in units, neighbour)`` pairs."""
        start = self.ptr[units]
        count = self.ptr[units + 1] - start
        offset = np.repeat(start - np.cumsum(count) + count, count)
        return np.repeat(np.arange(len(units)), count), self.idx[offset + np.arange(count.sum())]


def conflict_neighbours(units: UnitArrays, safety_distance_m: float) -> Neighbours:
    """Per unit, the other units it conflicts with: base positions (or any of their
    shoulder points) closer than the safety distance (Euclidean), or the same tree."""
    n = len(units)
    pairs = [np.zeros((0, 2), dtype=np.int64)]
    if safety_distance_m > 0 and n:
        close = cKDTree(units.xy).query_pairs(safety_distance_m, output_type="ndarray")
        gap = np.hypot(*(units.xy[close[:, 0]] - units.xy[close[:, 1]]).T)
        pairs.append(close[gap < safety_distance_m].astype(np.int64))
    if safety_distance_m > 0 and len(units.shoulder_xy):
        close = cKDTree(units.shoulder_xy).query_pairs(safety_distance_m, output_type="ndarray")
        gap = np.hypot(*(units.shoulder_xy[close[:, 0]] - units.shoulder_xy[close[:, 1]]).T)
        owners = units.shoulder_owner[close[gap < safety_distance_m]]
        pairs.append(owners[owners[:, 0] != owners[:, 1]])
    order = np.argsort(units.tree_code, kind="stable")
    for group in np.split(order, np.flatnonzero(np.diff(units.tree_code[order])) + 1):
        if len(group) > 1:
            a, b = np.triu_indices(len(group), 1)
            pairs.append(np.column_stack([group[a], group[b]]))
    both = np.concatenate(pairs)
    both = np.unique(np.concatenate([both, both[:, ::-1]]), axis=0)
    ptr = np.searchsorted(both[:, 0], np.arange(n + 1))
    return Neighbours(ptr=ptr, idx=both[:, 1].copy(), safety_distance_m=float(safety_distance_m))


PASSING_ROUNDS_PER_PAIR = 4


def _route_times(
    route: np.ndarray,
    drive_s: np.ndarray,
    service_s: np.ndarray,
    near: Neighbours,
    stand: np.ndarray,
    deadline_s: float = np.inf,
    floor_s: np.ndarray | None = None,
    near_rows: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Arrival times and departures of one route around the committed ``stand`` intervals;
    None once the route cannot end before ``deadline_s`` (its time so far plus the rest
    of its drives and work without waits reaches it).

    Step by step: a robot leaves when its work is done (or at its ``lower`` limit),
    arrives after the drive, and waits where it is for whatever a committed interval
    near its next spot demands; when it cannot leave its spot in time for a robot
    arriving nearby, it goes back one step (``lower``; ``floor_s``: earliest departures
    given, see :mod:`orchard.fleet.passing`). ``near_rows``: ``near.rows(route)``, when
    known. Compiled: :mod:`orchard.fleet.route_times`."""
    n = len(route)
    lower = np.zeros(n) if floor_s is None else np.array(floor_s, dtype=np.float64)
    drive = np.ascontiguousarray(drive_s, dtype=np.float64)
    service = np.ascontiguousarray(service_s[route], dtype=np.float64)
    step, other = near.rows(route) if near_rows is None else near_rows
    hit = ~np.isnan(stand[other, 0])
    p_step, intervals = step[hit], stand[other[hit]]
    p_ptr = np.searchsorted(p_step, np.arange(n + 1))
    ok, arrive, leave = route_times(
        drive, service, lower, np.ascontiguousarray(p_step, dtype=np.int64),
        np.ascontiguousarray(intervals[:, 0]), np.ascontiguousarray(intervals[:, 1]),
        p_ptr.astype(np.int64), float(deadline_s),
    )  # fmt: skip
    return (arrive, leave) if ok else None


def schedule_arrays(
    routes: Sequence[Sequence[int]],
    units: UnitArrays,
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    drive_speed_m_s: float,
    near: Neighbours,
    priority: Sequence[int],
    deadline_s: float = np.inf,
    drives_m: Sequence[np.ndarray] | None = None,
    memo: RouteMemo | None = None,
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]] | int:
    """Per robot ``(drive_m, leave_s, arrive_s)`` arrays, robots in ``priority`` order;
    or the first robot that cannot end before ``deadline_s`` (the schedule is given up
    there: waits only add, so its makespan would reach the deadline). ``drives_m``:
    each route's drives (:func:`route_drives`), when known; ``memo``: each route's
    drives and stretches kept from earlier schedules of the same units."""
    memo = RouteMemo(units, depots, layout) if memo is None else memo
    if drives_m is None:
        drives_m = route_drives(routes, units, depots, layout, memo)
    stand = np.full((len(units), 2), np.nan)
    out: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = [
        (np.zeros(0), np.zeros(0), np.zeros(0)) for _ in routes
    ]
    ready = ready_times(depots)
    spots = stand_ranges(units, layout)
    committed = Occupancy.join([])  # the robots timed so far, in priority order
    for r in priority:
        route = np.asarray(routes[r], dtype=np.int64)
        if not len(route):
            continue
        drive_m = drives_m[r]
        # A late start is a longer first drive: depots are not checked for conflicts.
        drive_s = drive_m / drive_speed_m_s
        drive_s[0] += ready[r]
        timed = _passing_times(
            route, drive_m, drive_s, units, near, stand, deadline_s,
            memo.stretches(r, routes[r]), spots, committed, drive_speed_m_s,
        )  # fmt: skip
        if timed is None:
            return int(r)
        arrive, leave, occupied = timed
        committed = Occupancy.join([committed, occupied])
        leave[0] += ready[r]
        stand[route, 0] = arrive
        stand[route[:-1], 1] = leave[1:]
        stand[route[-1], 1] = arrive[-1] + units.service_s[route[-1]]
        out[r] = (drive_m, leave, arrive)
    return out


def route_stretches_of(
    route: np.ndarray, depot: AislePoint, units: UnitArrays, layout: AisleLayout
) -> Stretches:
    """The stretches of aisle a route's drives cover within the rows (from its depot)."""
    a, x, f = units.aisle[route], units.x_m[route], units.face[route]
    from_a, from_x = np.r_[depot.aisle, a[:-1]], np.r_[depot.x_m, x[:-1]]
    from_f = np.r_[0, f[:-1]]
    return route_stretches(layout, from_a, from_x, a, x, from_f * f < 0)


def _passing_times(
    route: np.ndarray,
    drive_m: np.ndarray,
    drive_s: np.ndarray,
    units: UnitArrays,
    near: Neighbours,
    stand: np.ndarray,
    deadline_s: float,
    stretches: Stretches,
    spots: tuple[np.ndarray, np.ndarray],
    committed: Occupancy,
    speed_m_s: float,
) -> tuple[np.ndarray, np.ndarray, Occupancy] | None:
    """:func:`_route_times`, then later departures wherever a drive or stand of this
    robot would meet a committed robot's drive or stand in an aisle (see
    :mod:`orchard.fleet.passing`), until none does; with this robot's occupancies."""
    floor = np.zeros(len(route))
    extra_s = drive_s - drive_m / speed_m_s  # the first drive's wait at its depot
    # each round moves one occupancy past the end of committed ones it met, which it
    # never meets again: the rounds are bounded by the pairs; this bound is far above
    rows = near.rows(route)  # the same every round
    for _ in range(PASSING_ROUNDS_PER_PAIR * (len(route) + 1) * (len(committed.t0) + 1)):
        timed = _route_times(route, drive_s, units.service_s, near, stand, deadline_s, floor, rows)
        if timed is None:
            return None
        arrive, leave = timed
        end = float(arrive[-1] + units.service_s[route[-1]])
        occupied = occupancy(
            route, stretches, arrive - drive_m / speed_m_s, arrive, end, units, spots, speed_m_s
        )
        hit = first_conflict(occupied, committed, near.safety_distance_m)
        if hit is None:
            return arrive, leave, occupied
        k, until = hit
        step = int(occupied.step[k])
        if occupied.drive[k]:  # reach that stretch only once the other has left it
            need = until - float(occupied.in_s[k]) - float(extra_s[step])
        else:  # arrive only once the other's drive has passed
            need = until - float(drive_s[step])
        floor[step] = max(float(floor[step]), need)
    raise RuntimeError("the aisle timing did not settle (a bug in orchard.fleet.schedule)")


def route_drives(
    routes: Sequence[Sequence[int]],
    units: UnitArrays,
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    memo: RouteMemo | None = None,
) -> list[np.ndarray]:
    """Per robot, the drive lengths (m) into each unit of its route, from its depot on
    (from ``memo`` when given: read-only arrays kept per robot and route)."""
    if memo is not None:
        return [memo.drives_m(r, route) for r, route in enumerate(routes)]
    return [route_drive_m(route, depots[r], units, layout) for r, route in enumerate(routes)]


def route_drive_m(
    route: Sequence[int] | np.ndarray, depot: AislePoint, units: UnitArrays, layout: AisleLayout
) -> np.ndarray:
    """The drive lengths (m) into each unit of one route, from ``depot`` on."""
    idx = np.asarray(route, dtype=np.int64)
    drive_m = np.empty(len(idx))
    if len(idx):
        a, x, f = units.aisle[idx], units.x_m[idx], units.face[idx]
        drive_m[0] = drive_lengths(layout, depot.aisle, depot.x_m, a[0], x[0])
        drive_m[1:] = drive_lengths(layout, a[:-1], x[:-1], a[1:], x[1:], f[:-1], f[1:])
    return drive_m


class RouteMemo:
    """What a route's schedule needs that no other robot changes, kept per robot and
    route: its drives (m) and the stretches of aisle they cover. A split tries
    thousands of schedules that each change one or two routes (:mod:`orchard.fleet.waits`),
    so the other routes' parts come from here. The arrays are read-only: they are
    shared by every schedule of that route. One memo per set of units, depots and
    layout."""

    def __init__(
        self, units: UnitArrays, depots: Sequence[AislePoint], layout: AisleLayout
    ) -> None:
        self.units, self.depots, self.layout = units, depots, layout
        self._drives: dict[tuple[int, tuple[int, ...]], np.ndarray] = {}
        self._stretches: dict[tuple[int, tuple[int, ...]], Stretches] = {}

    def drives_m(self, robot: int, route: Sequence[int]) -> np.ndarray:
        return self._kept(self._drives, robot, route, _frozen_drives)

    def stretches(self, robot: int, route: Sequence[int]) -> Stretches:
        return self._kept(self._stretches, robot, route, _frozen_stretches)

    def _kept(
        self,
        store: dict[tuple[int, tuple[int, ...]], Any],
        robot: int,
        route: Sequence[int],
        make: Callable[[np.ndarray, AislePoint, UnitArrays, AisleLayout], Any],
    ) -> Any:
        key = (robot, tuple(route))
        found = store.get(key)
        if found is None:
            idx = np.asarray(route, dtype=np.int64)
            found = store[key] = make(idx, self.depots[robot], self.units, self.layout)
        return found


def _frozen_drives(
    route: np.ndarray, depot: AislePoint, units: UnitArrays, layout: AisleLayout
) -> np.ndarray:
    drive_m = route_drive_m(route, depot, units, layout)
    drive_m.flags.writeable = False
    return drive_m


def _frozen_stretches(
    route: np.ndarray, depot: AislePoint, units: UnitArrays, layout: AisleLayout
) -> Stretches:
    found = route_stretches_of(route, depot, units, layout)
    for name in ("step", "aisle", "x_lo", "x_hi", "in_m", "out_m"):
        getattr(found, name).flags.writeable = False
    return found


def unconstrained_finish(
    routes: Sequence[Sequence[int]],
    units: UnitArrays,
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    drive_speed_m_s: float,
) -> np.ndarray:
    """Per robot finish time with no safety waits."""
    finish = np.zeros(len(routes))
    ready = ready_times(depots)
    for r, route in enumerate(routes):
        if len(route):
            idx = np.asarray(route, dtype=np.int64)
            a, x, f = units.aisle[idx], units.x_m[idx], units.face[idx]
            first = drive_lengths(layout, depots[r].aisle, depots[r].x_m, a[0], x[0])
            steps = drive_lengths(layout, a[:-1], x[:-1], a[1:], x[1:], f[:-1], f[1:])
            drive = np.concatenate([[first], steps])
            drive = drive.sum()
            finish[r] = ready[r] + drive / drive_speed_m_s + units.service_s[idx].sum()
    return finish


def default_priority(finish_s: np.ndarray) -> list[int]:
    """Longest route first (ties by robot index): it gets no waits."""
    return [int(r) for r in np.lexsort((np.arange(len(finish_s)), -finish_s))]


def check_speed(drive_speed_m_s: float, safety_distance_m: float) -> None:
    if not (np.isfinite(drive_speed_m_s) and drive_speed_m_s > 0):
        raise InputError(f"drive_speed_m_s must be > 0, got {drive_speed_m_s!r}")
    if not (np.isfinite(safety_distance_m) and safety_distance_m >= 0):
        raise InputError(f"safety_distance_m must be >= 0, got {safety_distance_m!r}")


def timelines_of(
    times: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
    routes: Sequence[Sequence[int]],
    units: Sequence[WorkUnit],
    arrays: UnitArrays,
    depots: Sequence[AislePoint],
) -> tuple[Timeline, ...]:
    out = []
    for r, ((drive_m, leave, arrive), route) in enumerate(zip(times, routes, strict=True)):
        steps = []
        for i, u in enumerate(route):
            end = float(arrive[i] + arrays.service_s[u])
            steps.append(
                Step(
                    unit=int(u),
                    unit_id=units[u].id,
                    tree=units[u].tree,
                    xy=(float(arrays.xy[u, 0]), float(arrays.xy[u, 1])),
                    drive_start_s=float(leave[i]),
                    drive_end_s=float(arrive[i]),
                    work_start_s=float(arrive[i]),
                    work_end_s=end,
                    drive_m=float(drive_m[i]),
                    shoulder_xy=units[u].shoulder_xy,
                )
            )
        out.append(Timeline(robot=r, depot=depots[r], steps=tuple(steps)))
    return tuple(out)


def schedule_routes(
    routes: Sequence[Sequence[int]],
    units: Sequence[WorkUnit],
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    drive_speed_m_s: float,
    *,
    safety_distance_m: float,
    priority: Sequence[int] | None = None,
) -> tuple[Timeline, ...]:
    """Timelines of ``routes`` (unit indices per robot, robot ``r`` starting at
    ``depots[r]``), with waits inserted so that no two robots stand in conflict
    (see the module docstring). ``priority`` orders the robots (first: never
    waits); default: longest route first."""
    check_speed(drive_speed_m_s, safety_distance_m)
    if len(routes) != len(depots):
        raise InputError(f"{len(routes)} routes for {len(depots)} depots")
    arrays = UnitArrays.of(units, layout)
    layout.check_points(*point_arrays(depots), what="depot")
    seen = np.zeros(len(units), dtype=np.int64)
    for route in routes:
        if len(route) and (min(route) < 0 or max(route) >= len(units)):
            raise InputError(f"route holds unit index out of 0..{len(units) - 1}: {list(route)}")
        np.add.at(seen, np.asarray(route, dtype=np.int64), 1)
    if np.any(seen > 1):
        raise InputError(f"unit {units[int(np.argmax(seen > 1))].id!r} is in more than one route")
    if priority is None:
        priority = default_priority(
            unconstrained_finish(routes, arrays, depots, layout, drive_speed_m_s)
        )
    if sorted(priority) != list(range(len(routes))):
        raise InputError(f"priority must be a permutation of 0..{len(routes) - 1}, got {priority}")
    near = conflict_neighbours(arrays, safety_distance_m)
    times = schedule_arrays(routes, arrays, depots, layout, drive_speed_m_s, near, priority)
    assert not isinstance(times, int)  # no deadline: every robot is timed
    return timelines_of(times, routes, units, arrays, depots)
