"""Zones of one tree side made workable: where each shoulder stands and what it picks.

The zoning (``cover`` or ``hopp``) groups apples by distance only. Here every
zone's centre is slid out of the canopy to where the arm's straight approach
reaches most of its apples, freed from wood and kept in the lift range; apples
that no zone reaches are zoned again among themselves (``ORPHAN_ROUNDS``), and
the rest get zones placed around them (:mod:`orchard.reach.orphans`). Last,
zones whose apples other zones can all pick are dropped, smallest first.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from orchard.collision import FclScene, reachable_from
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.reach.approach import arm_sweep
from orchard.reach.orphans import orphan_zones
from orchard.reach.outward import best_center
from orchard.reach.sides import Side
from orchard.reach.zone_fix import (
    UNREACHED,
    WorkZone,
    absorb_small_zones,
    assign_reach,
    free_zones,
)
from orchard.world.tree import Tree
from orchard.zones import fit_zones


@dataclass(frozen=True, eq=False)
class PlacedZones:
    """Workable zones of one side and what it took to get them."""

    zones: list[WorkZone]
    lost: list[tuple[int, str]]  # (apple index, reason)
    lower_bound: int  # certified bound on this side's zones (obstacle-free)
    centers_moved: int
    zones_split: int
    apples_reassigned: int


def place_zones(
    tree: Tree,
    side: Side,
    scene: FclScene,
    robot: Robot,
    params: PlanParams,
    beta_m: float,
    seed: int,
) -> PlacedZones:
    """Zone the side's apples and make every zone workable (see the module docstring).

    ``scene`` answers both the shoulder's checks (its sphere radius) and the arm's
    (``segment_free_radius`` with the arm's radius)."""
    shoulder = arm = scene
    zoning = fit_zones(tree.apple_xyz[side.apples], beta_m, method=params.zoning, seed=seed)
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
        lambda near: _banded(side, near, beta_m),
        arm_radius_m=arm_radius_m(robot),
        stem_allowance_m=stem_m(params, robot),
    )
    lost = gone + [(a, UNREACHED) for a in still]
    kept, _ = absorb_small_zones(
        tree.apple_xyz,
        tree.apple_radius_m,
        work + extra,
        beta_m,
        arm,
        arm_radius_m(robot),
        stem_m(params, robot),
    )
    return PlacedZones(kept, lost, zoning.lower_bound, moved, split, reassigned)


ORPHAN_ROUNDS = 2


def _banded(side: Side, near: np.ndarray, beta_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The side's box with its heights those the lift reaches all around ``near`` (within
    ``beta / 2`` seen from above; on flat ground, the box itself): a zone's centre is
    clipped into it."""
    band = side.lift_band_m(near, beta_m / 2.0)
    lo, hi = side.lo.copy(), side.hi.copy()
    lo[2], hi[2] = band
    return lo, hi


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
        boxes = [_banded(side, c, self.beta_m) for c in centers]
        placed = np.array(
            [
                best_center(
                    centers[z],
                    tree.apple_xyz[g],
                    self.beta_m,
                    tree.base_xyz,
                    side.name,
                    _reach_score(self.shoulder, self.arm, tree, g, self.robot, self.params),
                    *boxes[z],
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
            [(float(lo[2]), float(hi[2])) for lo, hi in boxes],
            self.seed,
        )
        work, blocked, reassigned = assign_reach(
            tree.apple_xyz,
            tree.apple_radius_m,
            work,
            self.beta_m,
            self.arm,
            arm_radius_m(self.robot),
            stem_m(self.params, self.robot),
        )
        return work, gone, [a for a, _ in blocked], moved, split, reassigned


def arm_radius_m(robot: Robot) -> float:
    """Radius of the sphere every planned approach is swept with (arm plus clearance)."""
    return arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, 0.0)[0]


def stem_m(params: PlanParams, robot: Robot) -> float:
    """Length of the arm sweep left unchecked before an apple's centre, beyond its radius:
    ``stem_allowance_m`` is measured from the apple's surface to the arm's rounded tip, so
    the sweep of a sphere of the arm's radius stops that radius earlier."""
    return arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, params.stem_allowance_m)[1]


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
            arm_radius_m=arm_radius_m(robot),
            stem_allowance_m=stem_m(params, robot),
        )
        return int(ok.sum())

    return score
