"""An independent check that no two robots stand in conflict at the same time.

It reads only the timelines: a robot stands at a step's ``xy`` from the step's
``drive_end_s`` until it leaves (the next step's ``drive_start_s``, or the end of
work for its last step). Two standing intervals of different robots conflict
when they overlap in time and the two spots (or any two of the steps' shoulder
points) are closer than the safety distance, or the steps belong to the same
tree. Brute force over all pairs (in blocks), so it shares no logic with the
scheduler that inserts the waits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from orchard.fleet.timeline import Timeline

TOL = 1e-9
_BLOCK = 512


@dataclass(frozen=True)
class Conflict:
    """Robots ``robot_a`` (step ``step_a``) and ``robot_b`` stand too close at once."""

    robot_a: int
    step_a: int
    unit_a: str
    robot_b: int
    step_b: int
    unit_b: str
    distance_m: float  # between the bases, or the nearest shoulder points if nearer
    same_tree: bool
    start_s: float  # overlap of the two standing intervals
    end_s: float


def _shoulder_gap(p: np.ndarray, q: np.ndarray) -> float:
    if not (len(p) and len(q)):
        return np.inf
    return float(np.hypot(p[:, None, 0] - q[None, :, 0], p[:, None, 1] - q[None, :, 1]).min())


def find_conflicts(timelines: Sequence[Timeline], safety_distance_m: float) -> list[Conflict]:
    """Every conflicting pair of standing intervals, ordered by (robot, step) of the first."""
    rows = [
        (tl.robot, i, s.unit_id, s.tree, s.xy[0], s.xy[1], s.drive_end_s, tl.leave_s(i))
        for tl in timelines
        for i, s in enumerate(tl.steps)
    ]
    if not rows:
        return []
    robot = np.array([r[0] for r in rows])
    _, tree = np.unique(np.array([r[3] for r in rows], dtype=object), return_inverse=True)
    tree = np.asarray(tree).reshape(-1)
    xy = np.array([(r[4], r[5]) for r in rows], dtype=np.float64)
    t0 = np.array([r[6] for r in rows], dtype=np.float64)
    t1 = np.array([r[7] for r in rows], dtype=np.float64)
    shoulders = [
        np.asarray(s.shoulder_xy, dtype=np.float64).reshape(-1, 2)
        for tl in timelines
        for s in tl.steps
    ]
    found = []
    n = len(rows)
    for lo in range(0, n, _BLOCK):
        a = np.arange(lo, min(lo + _BLOCK, n))[:, None]
        b = np.arange(n)[None, :]
        dist = np.hypot(xy[a, 0] - xy[b, 0], xy[a, 1] - xy[b, 1])
        same_tree = tree[a] == tree[b]
        together = (b > a) & (robot[a] != robot[b]) & (t0[a] < t1[b] - TOL) & (t0[b] < t1[a] - TOL)
        for i, j in zip(*np.nonzero(together), strict=True):
            p, q = int(a[i, 0]), int(j)
            gap = min(float(dist[i, j]), _shoulder_gap(shoulders[p], shoulders[q]))
            if not (gap < safety_distance_m - TOL or same_tree[i, j]):
                continue
            found.append(
                Conflict(
                    robot_a=int(robot[p]),
                    step_a=rows[p][1],
                    unit_a=rows[p][2],
                    robot_b=int(robot[q]),
                    step_b=rows[q][1],
                    unit_b=rows[q][2],
                    distance_m=gap,
                    same_tree=bool(same_tree[i, j]),
                    start_s=float(max(t0[p], t0[q])),
                    end_s=float(min(t1[p], t1[q])),
                )
            )
    return found
