"""The per-tree stage: zones, free centres, reach, apple tours, collision-aware zone tours.

This is the unit of parallel work. It reads plain arrays only (a tree and the
wood around it), builds its own FCL scene and OMPL planners, and returns a
:class:`TreePlan` of plain arrays.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from orchard.collision import FclScene, MovePlanner, reachable_from
from orchard.errors import PlanningError
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.orphans import orphan_zones
from orchard.plan.outward import best_center
from orchard.plan.results import PlannedMove, SidePlan, TreePlan, TreeStats, ZonePlan
from orchard.plan.sides import Layout, Side, tree_sides
from orchard.plan.zone_fix import UNREACHED, WorkZone, assign_reach, free_zones
from orchard.tours import lazy_tour, tour_of_points
from orchard.world.tree import Tree
from orchard.zones import fit_zones


@dataclass(frozen=True, eq=False)
class Wood:
    """Obstacle geometry around a tree: capsules and a mesh (possibly empty)."""

    p0: np.ndarray
    p1: np.ndarray
    radius_m: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray

    @staticmethod
    def of(trees: list[Tree]) -> Wood:
        verts, faces, offset = [], [], 0
        for t in trees:
            verts.append(t.wood_vertices)
            faces.append(t.wood_faces + offset)
            offset += len(t.wood_vertices)
        return Wood(
            np.vstack([t.branch_p0 for t in trees]).reshape(-1, 3),
            np.vstack([t.branch_p1 for t in trees]).reshape(-1, 3),
            np.concatenate([t.branch_radius_m for t in trees]),
            np.vstack(verts).reshape(-1, 3),
            np.vstack(faces).reshape(-1, 3).astype(np.int64),
        )


def tree_seed(seed: int, tree_id: str) -> int:
    """A per-tree seed that depends on nothing but the run seed and the tree's id."""
    return int(np.random.SeedSequence([seed, zlib.crc32(tree_id.encode())]).generate_state(1)[0])


def _scene(wood: Wood, radius_m: float) -> FclScene:
    return FclScene(
        wood.p0,
        wood.p1,
        wood.radius_m,
        mesh_vertices=wood.vertices if len(wood.faces) else None,
        mesh_faces=wood.faces if len(wood.faces) else None,
        sphere_radius_m=radius_m,
    )


def plan_tree(tree: Tree, wood: Wood, layout: Layout, robot: Robot, params: PlanParams) -> TreePlan:
    """Plan one tree: zones, where the shoulder stands, what it picks, how it moves."""
    beta_m = params.beta_m if params.beta_m is not None else robot.beta_m
    seed = tree_seed(params.seed, tree.id)
    shoulder = _scene(wood, robot.swept_radius_m)
    arm = _scene(wood, robot.arm_radius_m)
    zones: list[ZonePlan] = []
    sides: list[SidePlan] = []
    lost: list[tuple[int, str]] = []
    stats = TreeStats()
    bound = 0
    for s, side in enumerate(tree_sides(tree, layout, robot, params.move_margin_m)):
        zoning = fit_zones(tree.apple_xyz[side.apples], beta_m, method=params.zoning, seed=seed)
        bound += zoning.lower_bound
        ctx = _SideContext(tree, side, shoulder, arm, robot, params, beta_m, seed)
        work, gone, orphans, moved, split, reassigned = ctx.reachable_zones(
            side.apples, zoning.centers, zoning.labels
        )
        for _ in range(ORPHAN_ROUNDS):
            if not orphans:
                break
            sub = fit_zones(tree.apple_xyz[orphans], beta_m, method="cover", seed=seed)
            more, gone2, orphans, moved2, split2, _ = ctx.reachable_zones(
                np.array(orphans), sub.centers, sub.labels
            )
            work += more
            gone += gone2
            moved += moved2
            split += split2
        extra, still = orphan_zones(
            tree.apple_xyz,
            tree.apple_radius_m,
            orphans,
            beta_m,
            shoulder,
            arm,
            side.lo,
            side.hi,
            arm_radius_m=robot.arm_radius_m,
            stem_allowance_m=_stem_m(params, robot),
        )
        work += extra
        lost += gone + [(a, UNREACHED) for a in still]
        # Relocated centres may lie just outside the side's box: the planning space holds them.
        nodes = np.vstack([side.access_xyz, *[z.center for z in work]])
        planner = MovePlanner(
            shoulder,
            np.minimum(side.lo, nodes.min(axis=0) - BOX_SLACK_M),
            np.maximum(side.hi, nodes.max(axis=0) + BOX_SLACK_M),
            seed=seed + s,
            budget_checks=params.ompl_budget_checks,
            optimize_checks=params.ompl_optimize_checks,
        )
        side_plan, side_zones, dropped = _route_side(
            tree, side, work, planner, robot, params, len(zones)
        )
        lost += dropped
        if side_plan is not None:
            sides.append(side_plan)
            zones += side_zones
        stats = stats + TreeStats(
            centers_moved=moved,
            zones_split=split,
            straight_checks=planner.n_straight_checks,
            blocked_moves=planner.n_blocked,
            ompl_calls=planner.n_ompl_calls,
            infeasible_moves=planner.n_infeasible,
            apples_reassigned=reassigned,
        )
    return TreePlan(tree.id, tuple(zones), tuple(sides), tuple(sorted(lost)), bound, stats)


def _route_side(
    tree: Tree,
    side: Side,
    work: list[WorkZone],
    planner: MovePlanner,
    robot: Robot,
    params: PlanParams,
    first_zone: int,
) -> tuple[SidePlan | None, list[ZonePlan], list[tuple[int, str]]]:
    """Order the zones of one side (closed loop from the access point) with real move costs."""
    dropped: list[tuple[int, str]] = []
    while work:
        nodes = np.vstack([side.access_xyz, *[z.center for z in work]])
        straight = np.linalg.norm(nodes[:, None, :] - nodes[None, :, :], axis=2)
        cache: dict[tuple[int, int], PlannedMove] = {}
        real_cost = _MoveCost(planner, nodes, cache)

        try:
            lazy = lazy_tour(straight, real_cost, start=0, closed=True, seed=params.seed)
        except PlanningError:
            worst = _least_connected(cache, len(nodes))
            dropped += [
                (int(a), "no collision-free shoulder path to its zone")
                for a in work[worst - 1].apples
            ]
            work = [z for k, z in enumerate(work) if k != worst - 1]
            continue
        order = [int(i) for i in lazy.tour.order]
        loop = order + [order[0]]
        moves = []
        for a, b in zip(loop[:-1], loop[1:], strict=True):
            if (a, b) in cache:
                moves.append(cache[(a, b)])
            else:
                moves.append(cache[(b, a)].reversed())
        zone_plans = []
        for rank, node in enumerate(order[1:]):
            zone = work[node - 1]
            pts = np.vstack([zone.center, tree.apple_xyz[zone.apples]])
            apple_tour = tour_of_points(pts, start=0, closed=True, seed=params.seed)
            picks = tuple(int(zone.apples[i - 1]) for i in apple_tour.order[1:])
            zone_plans.append(
                ZonePlan(
                    f"{tree.id}-z{first_zone + rank}",
                    side.name,
                    zone.center,
                    picks,
                    float(apple_tour.length),
                )
            )
        service_s = (
            sum(m.length_m for m in moves) / robot.shoulder_speed_m_s
            + sum(z.arm_m for z in zone_plans) / robot.arm_speed_m_s
            + sum(len(z.picks) for z in zone_plans) * robot.pick_s
        )
        plan = SidePlan(
            f"{tree.id}:{side.name}",
            side.name,
            side.access_xyz,
            tuple(range(first_zone, first_zone + len(zone_plans))),
            tuple(moves),
            service_s,
        )
        return plan, zone_plans, dropped
    return None, [], dropped


ORPHAN_ROUNDS = 2
BOX_SLACK_M = 0.05


@dataclass(frozen=True, eq=False)
class _SideContext:
    """What zone making on one tree side needs."""

    tree: Tree
    side: Side
    shoulder: FclScene
    arm: FclScene
    robot: Robot
    params: PlanParams
    beta_m: float
    seed: int

    def reachable_zones(
        self, apples: np.ndarray, centers: np.ndarray, labels: np.ndarray
    ) -> tuple[list[WorkZone], list[tuple[int, str]], list[int], int, int, int]:
        """Zones of a zoning made workable: centres where the arm reaches most apples,
        free of wood and in the lift range; apples no zone reaches come back as orphans.
        Returns (zones, lost apples, orphans, centres moved, zones split, reassigned)."""
        tree, side = self.tree, self.side
        groups = [apples[labels == z] for z in range(len(centers))]
        placed = np.array(
            [
                best_center(
                    centers[z],
                    tree.apple_xyz[g],
                    self.beta_m,
                    tree.base_xyz,
                    side.name,
                    _reach_score(self.shoulder, self.arm, tree, g, self.robot, self.params),
                    side.lo,
                    side.hi,
                )
                for z, g in enumerate(groups)
            ]
        ).reshape(-1, 3)
        work, gone, moved, split = free_zones(
            tree.apple_xyz,
            groups,
            placed,
            self.beta_m,
            self.shoulder,
            (side.lo[2], side.hi[2]),
            self.seed,
        )
        work, blocked, reassigned = assign_reach(
            tree.apple_xyz,
            tree.apple_radius_m,
            work,
            self.beta_m,
            self.arm,
            self.robot.arm_radius_m,
            _stem_m(self.params, self.robot),
        )
        return work, gone, [a for a, _ in blocked], moved, split, reassigned


def _stem_m(params: PlanParams, robot: Robot) -> float:
    """Length of the arm sweep left unchecked before an apple's centre, beyond its radius:
    ``stem_allowance_m`` is measured from the apple's surface to the arm's rounded tip, so
    the sweep of a sphere of the arm's radius stops that radius earlier."""
    return params.stem_allowance_m + robot.arm_radius_m


def _reach_score(
    shoulder: FclScene,
    arm: FclScene,
    tree: Tree,
    apples: np.ndarray,
    robot: Robot,
    params: PlanParams,
) -> Callable[[np.ndarray], int]:
    """Apples of a zone the arm reaches from a centre (-1 when the shoulder is in wood)."""

    def score(center: np.ndarray) -> int:
        if not shoulder.point_free(center):
            return -1
        ok = reachable_from(
            center,
            tree.apple_xyz[apples],
            tree.apple_radius_m[apples],
            arm,
            arm_radius_m=robot.arm_radius_m,
            stem_allowance_m=_stem_m(params, robot),
        )
        return int(ok.sum())

    return score


class _MoveCost:
    """Real cost of the move between two tour nodes; keeps every planned move."""

    def __init__(
        self, planner: MovePlanner, nodes: np.ndarray, cache: dict[tuple[int, int], PlannedMove]
    ) -> None:
        self.planner, self.nodes, self.cache = planner, nodes, cache

    def __call__(self, i: int, j: int) -> float:
        move = self.planner.move(self.nodes[i], self.nodes[j], key=i * len(self.nodes) + j)
        self.cache[(i, j)] = PlannedMove(move.path, move.length_m, move.status)
        return math.inf if move.status == "infeasible" else float(move.length_m)


def _least_connected(cache: dict[tuple[int, int], PlannedMove], n: int) -> int:
    """The zone node (1..n-1) with the most infeasible evaluated moves."""
    bad = np.zeros(n)
    for (i, j), move in cache.items():
        if move.status == "infeasible":
            bad[i] += 1
            bad[j] += 1
    bad[0] = -1
    return int(np.argmax(bad))
