"""Robots never meet in an aisle: each drive is timed around the other robots' drives
and stands there.

Between the rows' ends an aisle is one lane: a base driving along it towards another
robot (driving or standing) would meet it head on or drive through it. So, for two
robots, two *occupancies* of one aisle conflict when they overlap in time, their
stretches of the aisle come closer than the safety distance, and at least one of
them is a drive:

- a **drive** occupies each stretch of aisle it covers within the rows, from the
  moment the base enters the stretch to the moment it leaves it (drives run at the
  robot's drive speed along the path of :func:`orchard.fleet.travel.drive_path`);
- a **stand** occupies the base's spot (for a unit whose base follows the shoulder,
  the stretch its stops span) from arrival until the base drives off, or until the
  unit's work ends for the robot's last unit.

Two stands are the scheduler's own rule (:mod:`orchard.fleet.schedule`: spots, shoulder
points, same tree). The headlands are the fleet's manoeuvring space and are not
checked, as before; a robot that has finished its last unit is no longer counted.

A robot timed after others (priority order) resolves each conflict by leaving later:
a drive that would meet a committed occupancy starts so that it reaches that stretch
only after the occupancy ends, and a stand that a committed drive would cross starts
only after that drive has passed. Times only grow and every committed occupancy ends,
so this terminates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np

from orchard.fleet.layout import AisleLayout
from orchard.fleet.travel import headland_x
from orchard.fleet.work import UnitArrays

TOL = 1e-9
ON_LINE_M = 1e-6  # a shoulder point this close to its aisle's line is a base stop


@dataclass(frozen=True, eq=False)
class Stretches:
    """The stretches of aisle within the rows that a route's drives cover: drive
    ``step`` covers ``x_lo..x_hi`` of ``aisle`` between ``in_m`` and ``out_m`` metres
    after it starts."""

    step: np.ndarray  # (k,) int64
    aisle: np.ndarray  # (k,) int64
    x_lo: np.ndarray
    x_hi: np.ndarray
    in_m: np.ndarray
    out_m: np.ndarray


@dataclass(frozen=True, eq=False)
class Occupancy:
    """Occupancies of one robot: aisle, stretch, time window; ``drive`` marks drives
    (else stands); ``step`` is the route step (the drive into it, or standing at it);
    ``in_s`` is how long after its drive began a drive's occupancy starts."""

    aisle: np.ndarray
    x_lo: np.ndarray
    x_hi: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    drive: np.ndarray
    step: np.ndarray
    in_s: np.ndarray

    @staticmethod
    def join(parts: list[Occupancy]) -> Occupancy:
        if not parts:
            z = np.zeros(0)
            zi = np.zeros(0, dtype=np.int64)
            return Occupancy(zi, z, z, z, z, np.zeros(0, dtype=bool), zi, z)
        return Occupancy(
            np.concatenate([p.aisle for p in parts]),
            np.concatenate([p.x_lo for p in parts]),
            np.concatenate([p.x_hi for p in parts]),
            np.concatenate([p.t0 for p in parts]),
            np.concatenate([p.t1 for p in parts]),
            np.concatenate([p.drive for p in parts]),
            np.concatenate([p.step for p in parts]),
            np.concatenate([p.in_s for p in parts]),
        )

    @cached_property
    def by_aisle(
        self,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(ends, x_lo, x_hi, t0, t1, drive)``, sorted by aisle (stable): aisle ``a``'s
        occupancies are ``ends[a]:ends[a + 1]`` (computed once per object: a robot's
        rounds of :func:`first_conflict` all ask the same committed ones)."""
        order = np.argsort(self.aisle, kind="stable")
        top = int(self.aisle.max()) + 2 if len(self.aisle) else 1
        ends = np.searchsorted(self.aisle[order], np.arange(top))
        x_lo, x_hi, t0, t1, drive = (
            np.ascontiguousarray(getattr(self, f)[order])
            for f in ("x_lo", "x_hi", "t0", "t1", "drive")
        )
        return ends, x_lo, x_hi, t0, t1, drive


def _clipped(
    step: np.ndarray, aisle: np.ndarray, xa: np.ndarray, xb: np.ndarray, off_m: np.ndarray,
    west: float, east: float,
) -> tuple[np.ndarray, ...]:  # fmt: skip
    """The parts of straight drives ``xa -> xb`` (starting ``off_m`` into their drive)
    within ``west..east``, with the metres into the drive where each part starts and
    ends; parts wholly in a headland dropped."""
    ca, cb = np.clip(xa, west, east), np.clip(xb, west, east)
    keep = ~(((xa < west) & (xb < west)) | ((xa > east) & (xb > east)))
    in_m = off_m + np.abs(ca - xa)
    out_m = off_m + np.abs(cb - xa)
    return (
        step[keep], aisle[keep], np.minimum(ca, cb)[keep], np.maximum(ca, cb)[keep],
        in_m[keep], out_m[keep],
    )  # fmt: skip


def route_stretches(
    layout: AisleLayout,
    from_aisle: np.ndarray,
    from_x: np.ndarray,
    to_aisle: np.ndarray,
    to_x: np.ndarray,
    turn: np.ndarray,
) -> Stretches:
    """The stretches of each drive ``from -> to`` (one per route step) within the rows:
    along one aisle, or out along the first to the cheaper headland line and in along
    the second (the paths of :func:`orchard.fleet.travel.drive_path`, ``turn``: the
    base must face the other way at the end of a drive along one aisle)."""
    fa, ta = np.asarray(from_aisle, np.int64), np.asarray(to_aisle, np.int64)
    fx, tx = np.asarray(from_x, np.float64), np.asarray(to_x, np.float64)
    steps = np.arange(len(fa), dtype=np.int64)
    along = (fa == ta) & ~np.asarray(turn, dtype=bool)
    hx = headland_x(layout, fx, tx)
    across = layout.aisles_apart_m(fa, ta)
    w, e = layout.x_west_m, layout.x_east_m
    zero = np.zeros(len(fa))
    one = _clipped(steps[along], fa[along], fx[along], tx[along], zero[along], w, e)
    out = _clipped(steps[~along], fa[~along], fx[~along], hx[~along], zero[~along], w, e)
    back = _clipped(
        steps[~along], ta[~along], hx[~along], tx[~along],
        (np.abs(fx - hx) + across)[~along], w, e,
    )  # fmt: skip
    parts = [np.concatenate(p) for p in zip(one, out, back, strict=True)]
    order = np.lexsort((parts[4], parts[0]))
    return Stretches(*(p[order] for p in parts))


def stand_ranges(units: UnitArrays, layout: AisleLayout) -> tuple[np.ndarray, np.ndarray]:
    """Per unit, the stretch of its aisle its base stands on: its access point, widened
    to the base's stops where the base follows the shoulder (shoulder points on the
    aisle's line)."""
    lo, hi = units.x_m.copy(), units.x_m.copy()
    if len(units.shoulder_xy):
        owner = units.shoulder_owner
        on = np.abs(units.shoulder_xy[:, 1] - layout.aisle_y(units.aisle[owner])) < ON_LINE_M
        np.minimum.at(lo, owner[on], units.shoulder_xy[on, 0])
        np.maximum.at(hi, owner[on], units.shoulder_xy[on, 0])
    return lo, hi


def occupancy(
    route: np.ndarray,
    stretches: Stretches,
    drive_start_s: np.ndarray,
    arrive_s: np.ndarray,
    work_end_s: float,
    units: UnitArrays,
    stands: tuple[np.ndarray, np.ndarray],
    speed_m_s: float,
) -> Occupancy:
    """One robot's occupancies: its drives' stretches, timed from each drive's start at
    ``speed_m_s``, and its stands, from arrival to the next drive's start (the last
    until ``work_end_s``)."""
    n = len(route)
    begin = drive_start_s[stretches.step]
    d_in = stretches.in_m / speed_m_s
    drives = Occupancy(
        stretches.aisle, stretches.x_lo, stretches.x_hi,
        begin + d_in, begin + stretches.out_m / speed_m_s,
        np.ones(len(begin), dtype=bool), stretches.step, d_in,
    )  # fmt: skip
    leave = np.r_[drive_start_s[1:], work_end_s] if n else np.zeros(0)
    lo, hi = stands
    standing = Occupancy(
        units.aisle[route], lo[route], hi[route], np.asarray(arrive_s, np.float64), leave,
        np.zeros(n, dtype=bool), np.arange(n, dtype=np.int64), np.zeros(n),
    )  # fmt: skip
    return Occupancy.join([drives, standing])


def first_conflict(
    mine: Occupancy, committed: Occupancy, safety_distance_m: float
) -> tuple[int, float] | None:
    """The earliest of ``mine`` (by start time, then index) that conflicts with a
    committed occupancy, and the latest end among the committed ones it meets; None
    when there is none."""
    if not len(mine.t0) or not len(committed.t0):
        return None
    k, until = _first_conflict(
        np.argsort(mine.t0, kind="stable"), mine.aisle, mine.x_lo, mine.x_hi, mine.t0,
        mine.t1, mine.drive, *committed.by_aisle, safety_distance_m - TOL,
    )  # fmt: skip
    return None if k < 0 else (int(k), float(until))


@numba.njit(cache=True, nogil=True)
def _first_conflict(
    order: np.ndarray, aisle: np.ndarray, x_lo: np.ndarray, x_hi: np.ndarray,
    t0: np.ndarray, t1: np.ndarray, drive: np.ndarray, ends: np.ndarray,
    c_x_lo: np.ndarray, c_x_hi: np.ndarray, c_t0: np.ndarray, c_t1: np.ndarray,
    c_drive: np.ndarray, gap_below_m: float,
) -> tuple[int, float]:  # fmt: skip
    """:func:`first_conflict` over ``mine`` in ``order`` (start time, then index), the
    committed ones (``c_*``) sorted by aisle, aisle ``a``'s being ``ends[a]:ends[a + 1]``;
    ``(-1, 0.0)`` when none conflicts. Conflict: closer than ``gap_below_m``, overlapping
    in time by more than ``TOL``, at least one a drive."""
    for o in range(order.shape[0]):
        i = order[o]
        a = aisle[i]
        if a < 0 or a + 1 >= ends.shape[0]:
            continue
        found = False
        until = -np.inf
        for j in range(ends[a], ends[a + 1]):
            gap = max(c_x_lo[j] - x_hi[i], x_lo[i] - c_x_hi[j])
            if (
                gap < gap_below_m
                and t0[i] < c_t1[j] - TOL
                and c_t0[j] < t1[i] - TOL
                and (drive[i] or c_drive[j])
            ):
                found = True
                until = max(until, c_t1[j])
        if found:
            return i, until
    return -1, 0.0
