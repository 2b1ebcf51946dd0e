"""Expand a fleet split (units per robot, unit start times) into zone-by-zone routes."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from orchard.fleet.robot import Robot
from orchard.plan.base_moves import base_legs_m, base_stops, base_wait_s
from orchard.plan.results import PlannedMove, RobotRoute, RouteStep, SidePlan, ZonePlan

DrivePath = Callable[[np.ndarray, np.ndarray], np.ndarray]


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0


def _join(*paths: np.ndarray) -> np.ndarray:
    """Concatenate polylines that meet end to start, dropping repeated joints."""
    pts: list[np.ndarray] = []
    for path in paths:
        for p in path:
            if not pts or np.linalg.norm(pts[-1] - p) > 1e-12:
                pts.append(p)
    if len(pts) == 1:
        pts.append(pts[0])
    return np.array(pts)


def _leg_status(previous: SidePlan | None, entry: PlannedMove, drive_m: float) -> str:
    """A unit's first leg (way out, drive, way in): a detour if either shoulder part is."""
    if entry.status == "detour" or (previous is not None and previous.moves[-1].status == "detour"):
        return "detour"
    return "drive" if drive_m > 0 else entry.status


def expand_route(
    robot_id: str,
    depot: np.ndarray,
    units: Sequence[tuple[SidePlan, Sequence[ZonePlan]]],
    access_s: Sequence[float],
    drive: DrivePath,
    robot: Robot,
    *,
    lead_in: np.ndarray | None = None,
    clock_s: float = 0.0,
) -> RobotRoute:
    """Zone steps of one robot. ``access_s[i]`` is when the base reaches unit ``i``'s access
    point (the fleet schedule, waits included); every step's times follow from it. A
    step lasts its move, the robot's setup time (``zone_setup_s``, once per zone) and
    the arm's work.

    ``lead_in`` (a continuation): the shoulder's way from ``depot`` (where it is) to the
    point its base drives from, made before the first drive; no step starts before
    ``clock_s``."""
    steps: list[RouteStep] = []
    shoulder_here = np.asarray(depot, dtype=np.float64)
    lead = shoulder_here[None, :] if lead_in is None else np.asarray(lead_in, dtype=np.float64)
    lead_m = _length(lead)
    base_here = lead[-1]
    previous: SidePlan | None = None
    clock = float(clock_s)
    exit_wait_s = 0.0  # the previous unit's way out, when its base drives back slower
    for (unit, unit_zones), arrive_s in zip(units, access_s, strict=True):
        tree = unit.unit.split(":")[0]
        exit_move = previous.moves[-1].path if previous else lead
        drive_path = drive(base_here, unit.access_xyz)
        drive_m = _length(drive_path)
        stops = base_stops(
            unit.access_xyz, np.array([z.center for z in unit_zones]), unit.base_follows_m
        )
        legs = base_legs_m(unit.access_xyz, stops)
        for k, zone in enumerate(unit_zones):
            move = unit.moves[k]
            wait_s = base_wait_s(move.length_m, float(legs[k]), robot)
            if k == 0:
                path = _join(exit_move, drive_path, move.path)
                shoulder_m = (previous.moves[-1].length_m if previous else lead_m) + move.length_m
                leg_drive_m = drive_m
                move_s = (
                    shoulder_m / robot.shoulder_speed_m_s
                    + drive_m / robot.drive_speed_m_s
                    + exit_wait_s
                    + wait_s
                )
                entry_s = move.length_m / robot.shoulder_speed_m_s + wait_s
                start = max(clock, arrive_s - (move_s - entry_s))
                status = _leg_status(previous, move, drive_m)
            else:
                path, shoulder_m, leg_drive_m = move.path, move.length_m, 0.0
                move_s = shoulder_m / robot.shoulder_speed_m_s + wait_s
                start = clock
                status = move.status
            work_s = (
                robot.zone_setup_s
                + zone.arm_m / robot.arm_speed_m_s
                + len(zone.picks) * robot.pick_s
            )
            end = start + move_s + work_s
            steps.append(
                RouteStep(
                    zone=zone.id,
                    unit=unit.unit,
                    move=PlannedMove(path, _length(path), status),
                    shoulder_m=shoulder_m,
                    drive_m=leg_drive_m,
                    move_s=move_s,
                    picks=tuple(f"{tree}-a{a}" for a in zone.picks),
                    arm_m=zone.arm_m,
                    start_s=start,
                    end_s=end,
                    base_xy=stops[k].copy(),
                    access_xy=(
                        None
                        if np.array_equal(stops[k], unit.access_xyz[:2])
                        else unit.access_xyz[:2].copy()
                    ),
                )
            )
            clock = end
        shoulder_here = unit_zones[-1].center if unit_zones else unit.access_xyz
        base_here = unit.access_xyz
        exit_wait_s = base_wait_s(unit.moves[-1].length_m, float(legs[-1]), robot)
        previous = unit
    return RobotRoute(robot_id, np.asarray(depot, dtype=np.float64), tuple(steps), clock)
