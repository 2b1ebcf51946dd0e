"""Result objects of the planning stages (plain arrays: they cross process boundaries)."""

from __future__ import annotations

from dataclasses import astuple, dataclass

import numpy as np

from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.world.tree import World


@dataclass(frozen=True, eq=False)
class PlannedMove:
    """A shoulder move: waypoints, length, and how it was found."""

    path: np.ndarray  # (p, 3) from the previous shoulder position to the next
    length_m: float
    status: str  # "straight", "detour" (OMPL) or "drive" (along aisles)

    def reversed(self) -> PlannedMove:
        return PlannedMove(self.path[::-1].copy(), self.length_m, self.status)


@dataclass(frozen=True, eq=False)
class ZonePlan:
    """One harvesting zone: where the shoulder stands and the apples it picks, in order."""

    id: str  # "t12-z3"
    side: str
    center: np.ndarray  # (3,)
    picks: tuple[int, ...]  # apple indices of the tree, in pick order
    arm_m: float  # arm tip path: shoulder -> apples in order -> shoulder


@dataclass(frozen=True, eq=False)
class SidePlan:
    """The work on one side of a tree: a closed loop from the aisle access point.

    ``moves[0]`` goes from the access point to the first zone, ``moves[i]`` from
    zone ``i-1`` to zone ``i`` and ``moves[-1]`` from the last zone back out.
    ``base_follows_m``: how far along the aisle the shoulder may work from the base,
    which follows it that far behind (:mod:`orchard.plan.base_moves`); 0: the base
    stays at the access point.
    """

    unit: str  # "t12:south"
    side: str
    access_xyz: np.ndarray
    zones: tuple[int, ...]  # indices into TreePlan.zones, in visiting order
    moves: tuple[PlannedMove, ...]
    service_s: float
    base_follows_m: float = 0.0


@dataclass(frozen=True)
class TreeStats:
    """Work counters of one tree's planning."""

    centers_moved: int = 0
    zones_split: int = 0
    straight_checks: int = 0
    blocked_moves: int = 0
    ompl_calls: int = 0
    infeasible_moves: int = 0
    apples_reassigned: int = 0
    candidates: int = 0  # shoulder positions the reach-aware cover chose from
    exact_rejections: int = 0  # oracle answers the exact FCL confirmation overturned

    def __add__(self, other: TreeStats) -> TreeStats:
        return TreeStats(*(a + b for a, b in zip(astuple(self), astuple(other), strict=True)))


@dataclass(frozen=True, eq=False)
class TreePlan:
    """Everything planned for one tree, independent of the fleet."""

    tree: str
    zones: tuple[ZonePlan, ...]
    sides: tuple[SidePlan, ...]
    unreachable: tuple[tuple[int, str], ...]  # (apple index, reason)
    zones_lower_bound: int
    stats: TreeStats
    # LP bound of the reach-aware cover over its candidate positions (sum over sides):
    # no cover from those candidates needs fewer zones; not a bound over all of space.
    zones_candidate_lp_bound: float = 0.0


@dataclass(frozen=True, eq=False)
class RouteStep:
    """One zone of a robot's route: the move there, the picks, and when."""

    zone: str
    unit: str
    move: PlannedMove
    shoulder_m: float  # part of the move made by the shoulder (the rest is driving)
    drive_m: float
    move_s: float
    picks: tuple[str, ...]
    arm_m: float
    start_s: float
    end_s: float
    base_xy: np.ndarray  # where the robot's base stands while it works this zone
    # the unit's access point, where its first step enters the tree side (None: base_xy,
    # the base standing there for every zone of the unit)
    access_xy: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class RobotRoute:
    id: str
    depot: np.ndarray
    steps: tuple[RouteStep, ...]
    finish_s: float


@dataclass(frozen=True)
class PlanMetrics:
    zones: int
    zones_lower_bound: int  # certified, obstacle-free: apples pairwise farther than beta
    shoulder_moves: int
    shoulder_m: float
    arm_m: float
    drive_m: float
    makespan_s: float
    makespan_lower_bound_s: float
    efficiency: float
    unreachable: int
    straight_checks: int
    blocked_moves: int
    ompl_calls: int
    infeasible_moves: int
    centers_moved: int
    zones_split: int
    wait_s: float
    # LP bound of the reach-aware cover over its candidate shoulder positions (0 for
    # hopp): no cover from those candidates needs fewer zones; not a certificate over
    # all of space
    zones_candidate_lp_bound: float = 0.0
    # the same per tree rounded up (zone counts are whole), summed over trees
    zones_candidate_bound: int = 0


@dataclass(frozen=True, eq=False)
class Plan:
    """A whole plan: the world and robot it is for, per-tree plans and per-robot routes."""

    world: World
    robot: Robot
    params: PlanParams
    beta_m: float
    trees: tuple[TreePlan, ...]
    routes: tuple[RobotRoute, ...]
    metrics: PlanMetrics
