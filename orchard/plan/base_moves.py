"""Where a robot's base stands while its shoulder works each zone of a tree side.

The shoulder rides on its base: along the aisle it can work at most half the base's
length (``base_length_m / 2``) ahead of or behind the base's centre. A tree in a row
is narrower than that, and the base stays at the side's access point, in front of the
tree, for all its zones. A side longer than that (a hedge given whole, trees planted
far apart) has the base follow the shoulder along the aisle: for each zone it stands
at the point of its aisle nearest the access point that keeps the zone within reach
along the aisle, and it drives there while the shoulder moves (the base drives at
least as fast as its part of the way: its move along the aisle is never longer than
the shoulder's). A free-standing tree's base stays at its access point
(``follows_m == 0``).

A move's time is the longer of the shoulder's (its path at the shoulder speed) and
the base's (its drive at the drive speed; :func:`base_wait_s` is the difference when
the base's is longer); on a normal tree the base does not move, and the time is the
shoulder's, as before.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from orchard.fleet.robot import Robot
from orchard.plan.results import PlannedMove, ZonePlan


def base_follows_m(robot: Robot, in_row: bool) -> float:
    """How far along the aisle the shoulder may work from its base (0: the base stays
    at the access point: a free-standing tree, worked from one point)."""
    return float(robot.base_length_m) / 2.0 if in_row else 0.0


def base_stops(access_xyz: np.ndarray, centres: np.ndarray, follows_m: float) -> np.ndarray:
    """The base's (x, y) for each zone centre ``(k, 3)``, in the rows' frame."""
    access = np.asarray(access_xyz, dtype=np.float64).reshape(-1)
    c = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    stops = np.repeat(access[None, :2], len(c), axis=0)
    if follows_m > 0 and len(c):
        stops[:, 0] = np.clip(access[0], c[:, 0] - follows_m, c[:, 0] + follows_m)
    return stops


def base_legs_m(access_xyz: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """The base's drive for each move of a side's closed loop: access -> first stop,
    stop to stop, last stop -> access (``len(stops) + 1`` lengths)."""
    a = np.asarray(access_xyz, dtype=np.float64).reshape(-1)[:2]
    loop = np.vstack([a, np.asarray(stops, dtype=np.float64).reshape(-1, 2), a])
    return np.linalg.norm(np.diff(loop, axis=0), axis=1)


def base_wait_s(shoulder_m: float, base_m: float, robot: Robot) -> float:
    """What a shoulder move of ``shoulder_m`` takes longer than the shoulder's own time
    because the base drives ``base_m`` at the same time (0 when the base is as quick)."""
    return max(0.0, base_m / robot.drive_speed_m_s - shoulder_m / robot.shoulder_speed_m_s)


def zones_service_s(
    access_xyz: np.ndarray,
    moves: Sequence[PlannedMove],
    zones: Sequence[ZonePlan],
    robot: Robot,
    follows_m: float,
) -> float:
    """:func:`side_service_s` of a side's planned moves and zones."""
    return side_service_s(
        access_xyz,
        [m.length_m for m in moves],
        np.array([z.center for z in zones]).reshape(-1, 3),
        sum(z.arm_m for z in zones),
        sum(len(z.picks) for z in zones),
        robot,
        follows_m,
    )


def side_service_s(
    access_xyz: np.ndarray,
    move_lengths_m: Sequence[float],
    centres: np.ndarray,
    arm_m: float,
    picks: int,
    robot: Robot,
    follows_m: float,
) -> float:
    """A side's work: its moves (the closed loop from the access point through its
    zones), the arm's path and the picks."""
    legs = base_legs_m(access_xyz, base_stops(access_xyz, centres, follows_m))
    waits = sum(
        base_wait_s(float(m), float(b), robot) for m, b in zip(move_lengths_m, legs, strict=True)
    )
    return (
        sum(move_lengths_m) / robot.shoulder_speed_m_s
        + waits
        + arm_m / robot.arm_speed_m_s
        + picks * robot.pick_s
    )
