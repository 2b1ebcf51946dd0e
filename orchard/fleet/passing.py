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
        return Occupancy(*(np.concatenate([getattr(p, f) for p in parts]) for f in _FIELDS))


_FIELDS = ("aisle", "x_lo", "x_hi", "t0", "t1", "drive", "step", "in_s")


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
    best: tuple[float, int, float] | None = None
    by_aisle = np.argsort(committed.aisle, kind="stable")  # each aisle's committed, at once
    ends = np.searchsorted(committed.aisle[by_aisle], np.arange(int(committed.aisle.max()) + 2))
    for a in np.unique(mine.aisle).tolist():
        if a < 0 or a + 1 >= len(ends):
            continue
        j = by_aisle[ends[a] : ends[a + 1]]
        if not len(j):
            continue
        i = np.flatnonzero(mine.aisle == a)
        gap = np.maximum(
            committed.x_lo[j][None, :] - mine.x_hi[i][:, None],
            mine.x_lo[i][:, None] - committed.x_hi[j][None, :],
        )
        hit = (
            (gap < safety_distance_m - TOL)
            & (mine.t0[i][:, None] < committed.t1[j][None, :] - TOL)
            & (committed.t0[j][None, :] < mine.t1[i][:, None] - TOL)
            & (mine.drive[i][:, None] | committed.drive[j][None, :])
        )
        rows = np.flatnonzero(hit.any(axis=1))
        if not len(rows):
            continue
        k = rows[np.lexsort((i[rows], mine.t0[i][rows]))[0]]
        candidate = (float(mine.t0[i[k]]), int(i[k]), float(committed.t1[j][hit[k]].max()))
        if best is None or candidate[:2] < best[:2]:
            best = candidate
    return None if best is None else (best[1], best[2])
