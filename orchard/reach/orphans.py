"""New zones for apples no existing zone's arm can reach.

Apples hang off branches, so the arm must come from the side away from the
wood. For an apple without a zone we look for shoulder positions around it
(Fibonacci directions at a few distances inside the reach), keep those where
the shoulder is free, in the lift range and inside the side's box and the arm's
straight approach is clear, and pick the one that also reaches the most other
such apples (greedy, in apple order: deterministic).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from orchard.collision import FclScene, reachable_from
from orchard.reach.candidates import fibonacci_sphere
from orchard.reach.zone_fix import WorkZone

N_DIRECTIONS = 48
DISTANCE_FRACTIONS = (0.45, 0.7, 0.92)
TRY_BEST = 4


def orphan_zones(
    xyz: np.ndarray,
    radius_m: np.ndarray,
    orphans: list[int],
    beta_m: float,
    shoulder: FclScene,
    arm: FclScene,
    box: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    *,
    arm_radius_m: float,
    stem_allowance_m: float,
) -> tuple[list[WorkZone], list[int]]:
    """Zones that pick as many ``orphans`` as possible; returns (zones, apples left over).
    ``box(apple_xyz)``: the box a shoulder picking that apple stays in (the side's, its
    heights the lift's there)."""
    half = beta_m / 2.0
    directions = fibonacci_sphere(N_DIRECTIONS)
    left = sorted(orphans)
    todo = set(left)
    zones: list[WorkZone] = []
    lost: list[int] = []

    def reach(center: np.ndarray, apples: np.ndarray) -> np.ndarray:
        return reachable_from(
            center,
            xyz[apples],
            radius_m[apples],
            arm,
            arm_radius_m=arm_radius_m,
            stem_allowance_m=stem_allowance_m,
        )

    for a in left:
        if a not in todo:
            continue
        cands = np.vstack([xyz[a] + f * half * directions for f in DISTANCE_FRACTIONS])
        lo, hi = box(xyz[a])
        inside = np.all((cands >= lo) & (cands <= hi), axis=1)
        cands = cands[inside]
        free = [c for c in cands if shoulder.point_free(c)]
        good = [c for c in free if reach(c, np.array([a]))[0]]
        if not good:
            todo.discard(a)
            lost.append(a)
            continue
        rest = np.array(sorted(todo - {a}), dtype=np.int64)
        scored: list[tuple[int, int, np.ndarray, np.ndarray]] = []
        for c in good:
            near = rest[np.linalg.norm(xyz[rest] - c, axis=1) <= half] if len(rest) else rest
            scored.append((-len(near), len(scored), c, near))
        scored.sort(key=lambda t: (t[0], t[1]))
        best_center, best_members = scored[0][2], np.array([a])
        for _, _, c, near in scored[:TRY_BEST]:
            members = np.concatenate([[a], near[reach(c, near)]]) if len(near) else np.array([a])
            if len(members) > len(best_members):
                best_center, best_members = c, members
        members = np.sort(best_members.astype(np.int64))
        zones.append(WorkZone(np.asarray(best_center, dtype=np.float64), members))
        todo -= {int(m) for m in members}
    return zones, sorted(lost)
