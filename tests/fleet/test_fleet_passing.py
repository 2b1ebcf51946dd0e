"""Robots never meet in an aisle: hand-solved stretches and conflicts, a robot that must
wait for another to leave the aisle, and agreement with a brute-force sampler."""

from __future__ import annotations

import numpy as np
import pytest
from fleet_problems import orchard_units

from orchard.fleet import AisleLayout, AislePoint, Timeline, WorkUnit
from orchard.fleet.layout import headland_depots
from orchard.fleet.passing import Occupancy, first_conflict, route_stretches
from orchard.fleet.schedule import schedule_routes
from orchard.fleet.split import split_work
from orchard.fleet.travel import drive_path

LAYOUT = AisleLayout(
    n_rows=1, row0_y_m=0.0, row_spacing_m=3.5, x_west_m=0.0, x_east_m=10.0, headland_m=4.0
)


def test_stretches_of_a_drive_along_an_aisle_and_round_a_headland() -> None:
    # (aisle 0, x 3) -> (aisle 0, x 7): one stretch; (aisle 0, x 3) -> (aisle 1, x 2): out
    # to the west headland line (x = -2), 3.5 m across, back in: only the parts in 0..10
    s = route_stretches(
        LAYOUT, np.array([0, 0]), np.array([3.0, 3.0]), np.array([0, 1]), np.array([7.0, 2.0]),
        np.array([False, False]),
    )  # fmt: skip
    rows = sorted(
        zip(s.step.tolist(), s.aisle.tolist(), s.x_lo.tolist(), s.x_hi.tolist(),
            s.in_m.tolist(), s.out_m.tolist(), strict=True)
    )  # fmt: skip
    assert rows == [(0, 0, 3.0, 7.0, 0.0, 4.0), (1, 0, 0.0, 3.0, 0.0, 3.0),
                    (1, 1, 0.0, 2.0, 10.5, 12.5)]  # fmt: skip


def _occ(aisle: int, lo: float, hi: float, t0: float, t1: float, drive: bool) -> Occupancy:
    def a(v: float) -> np.ndarray:
        return np.array([v], dtype=np.float64)

    return Occupancy(
        np.array([aisle]), a(lo), a(hi), a(t0), a(t1), np.array([drive]),
        np.array([0]), a(0.0),
    )  # fmt: skip


def test_a_drive_meets_what_stands_or_drives_on_its_stretch_in_its_time() -> None:
    drive = _occ(0, 3.0, 7.0, 10.0, 14.0, True)
    assert first_conflict(drive, _occ(0, 5.0, 5.0, 0.0, 20.0, False), 2.0) == (0, 20.0)
    assert first_conflict(drive, _occ(0, 8.5, 8.5, 0.0, 20.0, False), 2.0) == (0, 20.0)
    assert first_conflict(drive, _occ(0, 9.5, 9.5, 0.0, 20.0, False), 2.0) is None  # 2.5 m
    assert first_conflict(drive, _occ(1, 5.0, 5.0, 0.0, 20.0, False), 2.0) is None  # aisle
    assert first_conflict(drive, _occ(0, 5.0, 5.0, 14.0, 20.0, False), 2.0) is None  # after
    assert first_conflict(drive, _occ(0, 0.0, 9.0, 11.0, 12.0, True), 2.0) == (0, 12.0)
    stand = _occ(0, 5.0, 5.0, 0.0, 20.0, False)  # two stands: the scheduler's own rule
    assert first_conflict(stand, _occ(0, 5.5, 5.5, 0.0, 20.0, False), 2.0) is None


def _first_conflict_by_hand(mine: Occupancy, committed: Occupancy, safety_m: float):
    """The definition, pair by pair: the earliest conflicting one of ``mine``."""
    tol = 1e-9
    for i in sorted(range(len(mine.t0)), key=lambda i: (mine.t0[i], i)):
        ends = [
            committed.t1[j]
            for j in range(len(committed.t0))
            if committed.aisle[j] == mine.aisle[i] and mine.aisle[i] >= 0
            and max(committed.x_lo[j] - mine.x_hi[i], mine.x_lo[i] - committed.x_hi[j])
            < safety_m - tol
            and mine.t0[i] < committed.t1[j] - tol and committed.t0[j] < mine.t1[i] - tol
            and (mine.drive[i] or committed.drive[j])
        ]  # fmt: skip
        if ends:
            return i, max(ends)
    return None


def _random_occupancy(rng: np.random.Generator, n: int) -> Occupancy:
    x = rng.uniform(0.0, 30.0, size=(n, 2))
    t = np.sort(rng.uniform(0.0, 100.0, size=(n, 2)), axis=1)
    t[: n // 4, 0] = t[0, 0]  # ties in start time: the lower index first
    return Occupancy(
        rng.integers(-1, 4, size=n), x.min(axis=1), x.max(axis=1), t[:, 0], t[:, 1],
        rng.random(n) < 0.5, np.arange(n), np.zeros(n),
    )  # fmt: skip


@pytest.mark.parametrize("seed", range(6))
def test_first_conflict_agrees_with_the_definition_pair_by_pair(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(40):
        mine = _random_occupancy(rng, int(rng.integers(1, 12)))
        committed = _random_occupancy(rng, int(rng.integers(1, 30)))
        got = first_conflict(mine, committed, 2.0)
        assert got == _first_conflict_by_hand(mine, committed, 2.0)


def test_a_robot_waits_until_the_one_working_in_its_way_has_left_the_aisle() -> None:
    """A works 100 s at x = 5; B's unit is at x = 8, behind A seen from the west
    headland line (x = -2) where both start: B may not drive past A, so it enters the
    rows (x = 0, 2 m from its depot) only once A's work is done. Before, B drove
    through A."""
    units = [WorkUnit("a", "ta", 0, 5.0, 100.0), WorkUnit("b", "tb", 0, 8.0, 10.0)]
    west = AislePoint(0, LAYOUT.west_x_m)
    a, b = schedule_routes([[0], [1]], units, [west, west], LAYOUT, 1.0, safety_distance_m=2.0)
    assert a.steps[0].drive_end_s == pytest.approx(7.0)  # -2 -> 5 at 1 m/s
    assert a.finish_s == pytest.approx(107.0)
    assert b.steps[0].drive_start_s + 2.0 == pytest.approx(a.finish_s)
    assert b.finish_s == pytest.approx(105.0 + 10.0 + 10.0)


def _positions(tl: Timeline, layout: AisleLayout, faces: list[int], grid: np.ndarray):
    """(x, y, driving) of the base at each time of ``grid``, at 1 m/s along its paths."""
    x, y = np.full(len(grid), np.nan), np.full(len(grid), np.nan)
    driving = np.zeros(len(grid), dtype=bool)
    here, face = AislePoint(tl.depot.aisle, tl.depot.x_m), 0
    first = tl.steps[0].drive_start_s if tl.steps else np.inf
    at = grid < first
    x[at], y[at] = here.x_m, float(layout.aisle_y(here.aisle))
    for i, s in enumerate(tl.steps):
        there = AislePoint(layout.aisle_of_y(s.xy[1]), s.xy[0])
        turn = here.aisle == there.aisle and face * faces[s.unit] < 0
        pts, length = drive_path(layout, here, there, turn=turn)
        on = (grid >= s.drive_start_s) & (grid < s.drive_end_s)
        if length > 0 and on.any():
            along = np.r_[0.0, np.cumsum(np.abs(np.diff(pts, axis=0)).sum(axis=1))]
            d = grid[on] - s.drive_start_s
            x[on], y[on] = np.interp(d, along, pts[:, 0]), np.interp(d, along, pts[:, 1])
            driving[on] = True
        at = (grid >= s.drive_end_s) & (grid < tl.leave_s(i))
        x[at], y[at] = s.xy
        here, face = there, faces[s.unit]
    return x, y, driving


def _meetings(timelines, layout, units, safety_m, dt_s=0.05):
    """Pairs of robots sampled in one aisle between the rows' ends, closer than
    ``safety_m``, at least one driving (a brute-force check of the scheduler's rule)."""
    end = max((t.finish_s for t in timelines), default=0.0)
    grid = np.arange(0.0, end, dt_s)
    faces = [u.face for u in units]
    tracks = [_positions(t, layout, faces, grid) for t in timelines]
    inside = [(p[0] >= layout.x_west_m) & (p[0] <= layout.x_east_m) for p in tracks]
    found = []
    for i in range(len(tracks)):
        for j in range(i + 1, len(tracks)):
            (xi, yi, di), (xj, yj, dj) = tracks[i], tracks[j]
            meet = (np.abs(yi - yj) < 1e-6) & (np.abs(xi - xj) < safety_m - 1e-6) & (di | dj)
            meet &= inside[i] & inside[j]
            if meet.any():
                found.append((i, j, float(grid[np.flatnonzero(meet)[0]])))
    return found


@pytest.mark.parametrize("seed", [1, 3, 4])  # the old scheduler let robots meet in these
def test_split_robots_never_meet_in_an_aisle_by_a_brute_force_sampler(seed: int) -> None:
    layout, units = orchard_units(3, 8, seed=seed, service=(20.0, 60.0))
    depots = headland_depots(layout, 4)
    plan = split_work(units, depots, layout, 1.0, safety_distance_m=2.0, seed=seed)
    assert _meetings(plan.timelines, layout, units, 2.0) == []
