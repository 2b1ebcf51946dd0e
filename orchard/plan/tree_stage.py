"""The per-tree stage: zones, free centres, reach, apple tours, collision-aware zone tours.

This is the unit of parallel work. It reads plain arrays only (a tree and the
wood around it), builds its own FCL scene and OMPL planners, and returns a
:class:`TreePlan` of plain arrays.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from orchard.collision import FclScene, MovePlanner
from orchard.collision.fast import KernelChecker, MeshKernelChecker
from orchard.collision.mesh_kernels import TriangleGrids
from orchard.errors import PlanningError
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.base_moves import base_follows_m, zones_service_s
from orchard.plan.lift_checker import LiftChecker
from orchard.plan.results import PlannedMove, SidePlan, TreePlan, TreeStats, ZonePlan
from orchard.reach.approach import arm_sweep
from orchard.reach.oracle import MARGIN_M, ReachOracle
from orchard.reach.placement import place_zones
from orchard.reach.sides import Layout, Side, tree_sides
from orchard.reach.zone_fix import WorkZone
from orchard.reach.zoning import reach_aware_zones
from orchard.tours import lazy_tour, tour_of_points
from orchard.world.tree import Tree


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


BOX_SLACK_M = 0.05


def _planning_box(side: Side, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box a side's moves are planned in: the side's box, grown to hold ``nodes``
    (the access point and the zones' positions; relocated centres may lie just outside
    the side's box) with ``BOX_SLACK_M`` around them across the ground, but not in
    height: there the box is the side's lift range (held by every node the zoning
    places), so no detour climbs above the lift or sinks below it."""
    lo = np.minimum(side.lo, nodes.min(axis=0) - BOX_SLACK_M)
    hi = np.maximum(side.hi, nodes.max(axis=0) + BOX_SLACK_M)
    lo[2] = min(side.lo[2], nodes[:, 2].min())
    hi[2] = max(side.hi[2], nodes[:, 2].max())
    return lo, hi


def reach_oracle(
    wood: Wood,
    scene: FclScene,
    robot: Robot,
    params: PlanParams,
    grids: TriangleGrids | None = None,
) -> ReachOracle:
    """The reach oracle of one tree (``grids``: mesh wood's triangle grids, if already
    built for the tree)."""
    has_mesh = len(wood.faces) > 0
    radius_m, stop_m = arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, params.stem_allowance_m)
    return ReachOracle(
        wood.p0,
        wood.p1,
        wood.radius_m,
        wood.vertices if has_mesh else None,
        wood.faces if has_mesh else None,
        scene,
        arm_radius_m=radius_m,
        stop_m=stop_m,
        grids=grids,
    )


def plan_tree(
    tree: Tree, wood: Wood, layout: Layout, robot: Robot, params: PlanParams, beta_m: float
) -> TreePlan:
    """Plan one tree: zones, where the shoulder stands, what it picks, how it moves.

    ``beta_m`` is the zone diameter, resolved once by the pipeline."""
    seed = tree_seed(params.seed, tree.id)
    scene = _scene(wood, robot.swept_radius_m)
    # OMPL's searches ask thousands of questions: the compiled kernels answer them (FCL
    # where a mesh sweep is within the margin of touching); FCL (``scene``) confirms
    # every move kept
    # mesh wood: one set of triangle grids for the reach oracle and the search
    grids = TriangleGrids.of_mesh(wood.vertices, wood.faces, MARGIN_M) if len(wood.faces) else None
    search = (
        MeshKernelChecker(
            wood.p0,
            wood.p1,
            wood.radius_m,
            wood.vertices,
            wood.faces,
            scene,
            sphere_radius_m=robot.swept_radius_m,
            margin_m=MARGIN_M,
            grids=grids,
        )  # fmt: skip
        if grids is not None
        else KernelChecker(wood.p0, wood.p1, wood.radius_m, sphere_radius_m=robot.swept_radius_m)
    )
    all_sides = tree_sides(tree, layout, robot, params.move_margin_m)
    zones: list[ZonePlan] = []
    sides: list[SidePlan] = []
    lp_bound = 0.0
    if params.zoning == "cover":
        oracle = reach_oracle(wood, scene, robot, params, grids)
        reach = reach_aware_zones(tree, all_sides, scene, oracle, beta_m, seed)
        work_by_side = reach.by_side
        bound, lp_bound, lost = reach.lower_bound, reach.candidate_lp_bound, list(reach.lost)
        stats = TreeStats(candidates=reach.n_candidates, exact_rejections=reach.rejected)
    else:
        placed = [place_zones(tree, side, scene, robot, params, beta_m, seed) for side in all_sides]
        work_by_side = [p.zones for p in placed]
        bound = sum(p.lower_bound for p in placed)
        lost = [a for p in placed for a in p.lost]
        stats = sum(
            (
                TreeStats(
                    centers_moved=p.centers_moved,
                    zones_split=p.zones_split,
                    apples_reassigned=p.apples_reassigned,
                )
                for p in placed
            ),
            TreeStats(),
        )
    for s, (side, work) in enumerate(zip(all_sides, work_by_side, strict=True)):
        # Relocated centres may lie just outside the side's box: the planning space holds them.
        lo, hi = _planning_box(side, np.vstack([side.access_xyz, *[z.center for z in work]]))
        # on flat ground the box's height is the lift range; on a slope the checkers add it
        lifted = None if side.ground.is_flat else LiftChecker(search, side)
        planner = MovePlanner(
            search if lifted is None else lifted,
            lo,
            hi,
            seed=seed + s,
            budget_checks=params.ompl_budget_checks,
            optimize_checks=params.ompl_optimize_checks,
            confirm=scene if lifted is None else lifted.over(scene),
        )
        side_plan, side_zones, dropped = _route_side(
            tree, side, work, planner, robot, params, len(zones), seed
        )
        lost += dropped
        if side_plan is not None:
            sides.append(side_plan)
            zones += side_zones
        stats = stats + TreeStats(
            straight_checks=planner.n_straight_checks,
            blocked_moves=planner.n_blocked,
            ompl_calls=planner.n_ompl_calls,
            infeasible_moves=planner.n_infeasible,
        )
    return TreePlan(
        tree.id,
        tuple(zones),
        tuple(sides),
        tuple(sorted(lost)),
        bound,
        stats,
        zones_candidate_lp_bound=lp_bound,
    )


def _route_side(
    tree: Tree,
    side: Side,
    work: list[WorkZone],
    planner: MovePlanner,
    robot: Robot,
    params: PlanParams,
    first_zone: int,
    seed: int,
) -> tuple[SidePlan | None, list[ZonePlan], list[tuple[int, str]]]:
    """Order the zones of one side (closed loop from the access point) with real move costs."""
    dropped: list[tuple[int, str]] = []
    while work:
        nodes = np.vstack([side.access_xyz, *[z.center for z in work]])
        straight = np.linalg.norm(nodes[:, None, :] - nodes[None, :, :], axis=2)
        cache: dict[tuple[int, int], PlannedMove] = {}
        real_cost = _MoveCost(planner, nodes, cache)

        try:
            lazy = lazy_tour(
                straight, real_cost, start=0, closed=True, seed=seed, effort=params.tour_effort
            )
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
            apple_tour = tour_of_points(
                pts, start=0, closed=True, seed=seed, effort=params.tour_effort
            )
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
        follows = base_follows_m(robot, math.isfinite(side.row_y_m))
        service_s = zones_service_s(side.access_xyz, moves, zone_plans, robot, follows)
        plan = SidePlan(
            f"{tree.id}:{side.name}",
            side.name,
            side.access_xyz,
            tuple(range(first_zone, first_zone + len(zone_plans))),
            tuple(moves),
            service_s,
            follows,
        )
        return plan, zone_plans, dropped
    return None, [], dropped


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
