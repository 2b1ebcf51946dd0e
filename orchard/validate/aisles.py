"""One lane per aisle: no robot's base drives through or into another robot's in an aisle.

Between the rows' ends an aisle is one lane. In a world of rows each robot's base
is followed through the plan, in the rows' frame:

- it **stands** on a unit's stretch of aisle (its bases' span: the steps of one
  ``unit`` in a row) from its arrival until its next drive starts, or until its last
  step ends;
- it **drives** from the unit it leaves (the ``access`` point of its last step, else
  that step's ``base``; for the first drive, where the robot starts) to the next,
  along the part of the move's ``path`` between those two points, at its
  ``drive_speed_m_s``, arriving when the move's way in begins (the move's time less
  the way in at ``shoulder_speed_m_s``, and less any wait for the base to reach its
  first stop).

Each stretch of aisle a drive covers within the rows, from when it enters to when it
leaves, and each stand is an occupancy. Two robots' occupancies of one aisle that
overlap in time, come closer than the larger safety distance and of which at least
one is a drive are a ``lane`` finding. Over sloped ground a drive along its path is
longer than in plan view, where the fleet's schedule measures it, so a robot may run
late against that schedule by its climbs since it last waited (a wait takes the
delay up): overlaps within the two robots' climb times (plus ``TIME_TOL_S``) are not
counted. On flat ground the climbs are 0 and the rule is exact. The headlands
and the time before a robot's first drive (its depot, or a continuation's start) are
not checked; two stands are the ``safety`` rule's. Free-standing trees (no rows) and
robots whose steps do not give their ``base`` are not checked.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from orchard.validate.base import aisle_lines
from orchard.validate.findings import Finding
from orchard.validate.moves import into_row_frame

TIME_TOL_S = 1e-6  # arithmetic, not a margin: the planner resolves to touching windows
LINE_TOL_M = 1e-6  # a path point this close to an aisle's line runs along it
PLACE_TOL_M = 1e-6


def _length(pts: np.ndarray) -> np.ndarray:
    """Arc length at each point of a polyline."""
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]


def _index_of(pts: np.ndarray, xy: np.ndarray, last: bool) -> int | None:
    near = np.flatnonzero(np.linalg.norm(pts - xy, axis=1) < PLACE_TOL_M)
    if not len(near):
        return None
    return int(near[-1] if last else near[0])


Occupied = tuple[int, float, float, float, float, bool, str, float]


def _track(
    robot: dict[str, Any], into_rows: Any, aisles: np.ndarray, x_lo: float, x_hi: float
) -> list[Occupied]:
    v_d, v_s = float(robot["drive_speed_m_s"]), float(robot["shoulder_speed_m_s"])
    route = robot["route"]
    if not route or any("base" not in step for step in route):
        return []  # where the base stands is not given: not checked (as the base rule)

    def rows_frame(p: Any) -> np.ndarray:  # points (x, y[, z]) in the rows' frame
        return np.asarray(into_rows(np.atleast_2d(np.asarray(p, dtype=np.float64))))

    def rows_xy(p: Any) -> np.ndarray:
        return rows_frame(p)[:, :2]

    def aisle_of(y: float) -> int:
        return int(np.argmin(np.abs(aisles - y)))

    visits: list[list[int]] = []
    for i, step in enumerate(route):  # a unit's steps in a row: one stand
        unit = step.get("unit")
        if visits and unit is not None and route[visits[-1][-1]].get("unit") == unit:
            visits[-1].append(i)
        else:
            visits.append([i])
    lead = robot.get("lead_in") or [robot["depot"]]
    here = rows_xy(lead[-1])[0]
    out: list[Occupied] = []
    stand_prev: tuple[int, float, float, float, str, float] | None = None
    lag = 0.0  # how late this robot may run against a schedule timed in plan view
    previous_end: float | None = None
    for visit in visits:
        first = route[visit[0]]
        where = f"{robot['id']} step {visit[0]} ({first['zone']})"
        bases = np.vstack([rows_xy(route[i]["base"]) for i in visit])
        access = rows_xy(first.get("access", first["base"]))[0]
        move = first["move"]
        path3 = rows_frame(move["path"])  # lengths are the path's own, in 3-D
        path = path3[:, :2]
        drive_m = float(move.get("drive_m", 0.0))
        begin = _index_of(path, here, last=False)
        end = _index_of(path, access, last=True)
        along = _length(path3)
        entry_m = float(along[-1] - along[end]) if end is not None else 0.0
        leg0 = float(abs(bases[0][0] - access[0]))
        wait0 = max(0.0, leg0 / v_d - entry_m / v_s)
        arrive = float(first["start_s"]) + float(move["time_s"]) - entry_m / v_s - wait0
        start = arrive - drive_m / v_d
        drive = (
            np.arange(begin, end + 1)
            if drive_m > 0 and begin is not None and end is not None and end > begin
            else None
        )  # the path's points of the drive between the two units
        climb_s = 0.0
        if drive is not None:  # over sloped ground a drive is longer than in plan view
            climb_s = max(0.0, drive_m - float(_length(path[drive])[-1])) / v_d
        waited = previous_end is not None and float(first["start_s"]) > previous_end + 1e-9
        lag = climb_s if waited else lag + climb_s
        if stand_prev is not None:
            a, lo, hi, t0, w, lag0 = stand_prev
            out.append((a, lo, hi, t0, start, False, w, max(lag0, lag)))
        if drive is not None:
            at = start + _length(path3[drive]) / v_d
            for k in range(len(drive) - 1):
                (xa, ya), (xb, yb) = path[drive[k]], path[drive[k + 1]]
                if abs(ya - yb) > LINE_TOL_M or abs(xa - xb) <= 0.0:
                    continue  # across a headland (or a point)
                a = aisle_of(ya)
                if abs(aisles[a] - ya) > LINE_TOL_M:
                    continue
                ca, cb = min(max(xa, x_lo), x_hi), min(max(xb, x_lo), x_hi)
                if ca == cb and (xa < x_lo or xa > x_hi):
                    continue  # wholly in a headland
                t_in = at[k] + abs(ca - xa) / v_d
                t_out = at[k] + abs(cb - xa) / v_d
                out.append((a, min(ca, cb), max(ca, cb), t_in, t_out, True, where, lag))
        xs = np.r_[bases[:, 0], access[0]]
        a = aisle_of(float(access[1]))
        stand_prev = (a, float(xs.min()), float(xs.max()), arrive, where, lag)
        here = access
        previous_end = float(route[visit[-1]]["end_s"])
    if stand_prev is not None:
        a, lo, hi, t0, w, lag0 = stand_prev
        out.append((a, lo, hi, t0, float(route[-1]["end_s"]), False, w, lag0))
    return out


def check_lanes(plan: dict[str, Any]) -> list[Finding]:
    """``lane`` findings: see the module docstring."""
    world = plan["world"]
    robots = plan["robots"]
    aisles = aisle_lines(world) if world.get("rows") else None
    if aisles is None or len(robots) < 2:
        return []
    into_rows = into_row_frame(world.get("row_frame"))
    x_lo = min(float(r["x_start_m"]) for r in world["rows"])
    x_hi = max(float(r["x_end_m"]) for r in world["rows"])
    tracks = [_track(r, into_rows, aisles, x_lo, x_hi) for r in robots]
    safety = max(float(r.get("safety_distance_m", 0.0)) for r in robots)
    findings = []
    for i in range(len(tracks)):
        for j in range(i + 1, len(tracks)):
            seen: set[tuple[str, str]] = set()
            for a, lo, hi, t0, t1, d, w, lag in tracks[i]:
                for b, lo2, hi2, u0, u1, e, w2, lag2 in tracks[j]:
                    if a != b or not (d or e) or (w, w2) in seen:
                        continue
                    gap = max(lo2 - hi, lo - hi2, 0.0)
                    if gap >= safety or min(t1, u1) - max(t0, u0) <= TIME_TOL_S + lag + lag2:
                        continue
                    seen.add((w, w2))
                    mine, theirs = ("driving" if d else "standing", "driving" if e else "standing")
                    message = (
                        f"{mine} {gap:.2f} m from {w2} ({theirs}) in one aisle from "
                        f"{max(t0, u0):.1f} s (limit {safety:g} m; an aisle is one lane)"
                    )
                    findings.append(Finding("lane", w, message))
    return findings
