"""Quick re-zoning of a changed tree: the apples still on it keep their zones.

What is left on a tree the robots have worked are the apples not reached yet,
those that failed and those found in the field. Each zone keeps its centre and
the apples it still has (their approaches were planned and checked from that
centre); a found apple joins the nearest zone of the tree within ``beta/2`` and
the arm's reach whose straight approach to it is clear of wood (the planner's
reach oracle decides); zones left empty are dropped. The moves between the
remaining zones are the old moves chained through the dropped zones' centres, so
they are as free of wood as before. A found apple no zone can pick sends the
tree to the full tree stage instead (:func:`patched_tree` returns None).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from orchard.collision import FclScene
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.base_moves import zones_service_s
from orchard.plan.results import PlannedMove, SidePlan, TreePlan, TreeStats, ZonePlan
from orchard.plan.tree_stage import Wood, reach_oracle
from orchard.reach.oracle import ReachOracle

REACH_TOL_M = 1e-9


def _oracle(wood: Wood, robot: Robot, params: PlanParams) -> ReachOracle:
    """The planner's reach oracle for ``wood``. Capsule wood is answered by the
    compiled capsule test alone (the FCL scene decides only what a mesh screen leaves
    uncertain), so it gets an empty scene, which is cheap to build."""
    has_mesh = len(wood.faces) > 0
    empty = np.zeros((0, 3))
    scene = FclScene(
        wood.p0 if has_mesh else empty,
        wood.p1 if has_mesh else empty,
        wood.radius_m if has_mesh else np.zeros(0),
        mesh_vertices=wood.vertices if has_mesh else None,
        mesh_faces=wood.faces if has_mesh else None,
        sphere_radius_m=robot.swept_radius_m,
    )
    return reach_oracle(wood, scene, robot, params)


def _chain(moves: Sequence[PlannedMove]) -> PlannedMove:
    pts: list[np.ndarray] = []
    for m in moves:
        for p in m.path:
            if not pts or np.linalg.norm(pts[-1] - p) > 1e-12:
                pts.append(p)
    if len(pts) == 1:
        pts.append(pts[0])
    path = np.array(pts)
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    status = "detour" if any(m.status == "detour" for m in moves) else "straight"
    return PlannedMove(path, length, status)


def _tour(center: np.ndarray, xyz: np.ndarray, order: list[int], extra: list[int]) -> list[int]:
    """``order`` with each of ``extra`` put where it lengthens the closed arm tour least."""
    tour = list(order)
    for a in extra:
        pts = [center, *[xyz[i] for i in tour], center]
        gains = [
            np.linalg.norm(pts[k] - xyz[a])
            + np.linalg.norm(xyz[a] - pts[k + 1])
            - np.linalg.norm(pts[k] - pts[k + 1])
            for k in range(len(pts) - 1)
        ]
        tour.insert(int(np.argmin(gains)), a)
    return tour


def _arm_m(center: np.ndarray, pts: np.ndarray) -> float:
    path = np.vstack([center, pts, center])
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def patched_tree(
    old: TreePlan,
    old_ids: Sequence[str],
    ids: Sequence[str],
    xyz: np.ndarray,
    radius_m: np.ndarray,
    found: Sequence[str],
    wood: Wood | None,
    robot: Robot,
    params: PlanParams,
    beta_m: float,
) -> TreePlan | None:
    """``old`` (picks index ``old_ids``) over the apples ``ids`` still on the tree (at
    ``xyz``, ``radius_m``); ``found``: those of ``ids`` no zone had (``wood``: the wood
    around the tree, needed when there are any). None when a found apple has no zone."""
    index = {a: i for i, a in enumerate(ids)}
    keep: list[list[int]] = [
        [index[old_ids[a]] for a in z.picks if old_ids[a] in index] for z in old.zones
    ]
    joined: list[list[int]] = [[] for _ in old.zones]
    if found:
        assert wood is not None
        oracle = _oracle(wood, robot, params)
        centers = np.array([z.center for z in old.zones]).reshape(-1, 3)
        limit = min(beta_m / 2.0, robot.reach_m) + REACH_TOL_M
        for a in found:
            i = index[a]
            gap = np.linalg.norm(centers - xyz[i], axis=1)
            near = [int(k) for k in np.argsort(gap, kind="stable") if gap[k] <= limit]
            if not near:
                return None
            clear = oracle.clear_approaches(
                centers[near],
                np.repeat(xyz[i][None, :], len(near), axis=0),
                np.full(len(near), radius_m[i]),
            )
            ok = [k for k, c in zip(near, clear, strict=True) if c]
            if not ok:
                return None
            joined[ok[0]].append(i)
    zones: list[ZonePlan] = []
    sides: list[SidePlan] = []
    for side in old.sides:
        alive = [k for k in side.zones if keep[k] or joined[k]]
        if not alive:
            continue
        first = len(zones)
        for k in alive:
            z = old.zones[k]
            order = _tour(z.center, xyz, keep[k], joined[k])
            zones.append(
                ZonePlan(z.id, z.side, z.center, tuple(order), _arm_m(z.center, xyz[order]))
            )
        pos = [side.zones.index(k) for k in alive]  # positions in the side's visiting order
        cuts = [0, *[p + 1 for p in pos], len(side.moves)]
        moves = tuple(_chain(side.moves[a:b]) for a, b in zip(cuts[:-1], cuts[1:], strict=True))
        mine = zones[first:]
        service_s = zones_service_s(side.access_xyz, moves, mine, robot, side.base_follows_m)
        sides.append(
            SidePlan(
                side.unit,
                side.side,
                side.access_xyz,
                tuple(range(first, len(zones))),
                moves,
                service_s,
                side.base_follows_m,
            )
        )
    unreachable = tuple(
        (index[old_ids[a]], reason) for a, reason in old.unreachable if old_ids[a] in index
    )
    covered = {i for z in zones for i in z.picks} | {a for a, _ in unreachable}
    if covered != set(range(len(ids))):
        return None
    return TreePlan(
        old.tree, tuple(zones), tuple(sides), unreachable, 1 if zones else 0, TreeStats()
    )
