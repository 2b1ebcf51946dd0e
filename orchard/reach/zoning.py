"""Zones of one tree chosen against the wood (the default, ``zoning = "cover"``).

Candidates of every side's workspace -> coverage by the reach oracle -> set cover ->
FCL confirmation. Each zone is worked from the side whose workspace holds its
shoulder position, so an apple near the row line may be picked from either aisle.
Because zones are not confined to one side's apples, the certified obstacle-free
bound is taken over all of the tree's apples (:func:`orchard.zones.zone_lower_bound`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchard.collision import FclScene
from orchard.reach.confirm import confirm_zones
from orchard.reach.cover import cover_tree, tree_coverage
from orchard.reach.oracle import ReachOracle
from orchard.reach.sides import Side
from orchard.reach.windows import cover_windows, split
from orchard.reach.zone_fix import WorkZone
from orchard.world.tree import Tree
from orchard.zones import zone_lower_bound


def out_of_lift(apple: np.ndarray, sides: list[Side], reach_m: float) -> str | None:
    """Why no shoulder reaches ``apple`` when it hangs beyond the lift's range plus the
    arm's reach above the ground under it (on every side); None otherwise."""
    if not sides:
        return None
    h = float(apple[2] - sides[0].ground.height_m(apple[:2]))
    lo = min(s.lift_m[0] for s in sides) - reach_m
    hi = max(s.lift_m[1] for s in sides) + reach_m
    if h > hi:
        return (
            "higher than the shoulder's lift reaches with the arm (more than lift_max_m + "
            f"reach_m = {hi:.2f} m above the ground)"
        )
    if h < lo:
        return (
            "lower than the shoulder's lift reaches with the arm (less than lift_min_m - "
            f"reach_m = {lo:.2f} m above the ground)"
        )
    return None


@dataclass(frozen=True, eq=False)
class TreeZones:
    """Workable zones of one tree, per side, and the bounds that came with them."""

    by_side: list[list[WorkZone]]  # zones of sides[i]
    lost: list[tuple[int, str]]  # (apple index, reason)
    lower_bound: int  # certified, obstacle-free, for the apples picked (pairwise > beta apart)
    candidate_lp_bound: float  # LP bound over this tree's candidates (not a certificate)
    n_candidates: int
    rejected: int  # oracle answers the exact FCL check overturned


def reach_aware_zones(
    tree: Tree,
    sides: list[Side],
    scene: FclScene,
    oracle: ReachOracle,
    beta_m: float,
    seed: int,
) -> TreeZones:
    """Zone the tree's apples by a set cover of free, clear-approach shoulder positions."""
    reach_m = beta_m / 2.0
    xyz, radius = tree.apple_xyz, tree.apple_radius_m
    windows = split(xyz, sides, beta_m)  # a long tree (a whole row) window by window
    chosen = (
        cover_windows(oracle, windows, xyz, radius, reach_m, seed)
        if windows
        else cover_tree(tree_coverage(oracle, sides, xyz, radius, reach_m), xyz, seed)
    )
    by_side: list[list[WorkZone]] = []
    lost = [(j, out_of_lift(xyz[j], sides, reach_m) or why) for j, why in chosen.unreachable]
    rejected = 0
    for s in range(len(sides)):
        done = confirm_zones(
            [z for side, z in chosen.zones if side == s],
            xyz,
            radius,
            scene,
            reach_m=reach_m,
            arm_radius_m=oracle.arm_radius_m,
            stop_m=oracle.stop_m,
        )
        by_side.append(done.zones)
        lost += done.lost
        rejected += done.rejected
    # the bound is for the apples the zones pick (those left unreachable need none)
    parts = [z.apples for zs in by_side for z in zs]
    picked = np.sort(np.concatenate(parts)) if parts else np.zeros(0, dtype=np.int64)
    bound = zone_lower_bound(xyz[picked], beta_m, seed=seed).value if len(picked) else 0
    return TreeZones(
        by_side,
        sorted(lost),
        bound,
        chosen.candidate_lp_bound,
        chosen.n_candidates,
        rejected,
    )
