"""Make zones workable: free shoulder positions, arms that reach, splits where needed."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from orchard.collision import FclScene, reachable_from, relocate_center
from orchard.zones import fit_zones

UNREACHED = "arm path blocked by wood from every zone within reach"
MAX_SPLIT_DEPTH = 4
SPLIT_SHRINK = 0.8


@dataclass(frozen=True, eq=False)
class WorkZone:
    center: np.ndarray
    apples: np.ndarray  # apple indices of the tree


@dataclass(frozen=True, eq=False)
class FixedZones:
    zones: tuple[WorkZone, ...]
    unreachable: tuple[tuple[int, str], ...]
    centers_moved: int
    zones_split: int
    apples_reassigned: int


def free_zones(
    xyz: np.ndarray,
    groups: list[np.ndarray],
    centers: np.ndarray,
    beta_m: float,
    scene: FclScene,
    z_ranges_m: list[tuple[float, float]],
    seed: int,
) -> tuple[list[WorkZone], list[tuple[int, str]], int, int]:
    """Move each centre to free space keeping its apples in reach, at a height of its
    ``z_ranges_m`` (the lift's, one per zone); split zones that cannot (the parts keep
    their zone's range)."""
    out: list[WorkZone] = []
    lost: list[tuple[int, str]] = []
    moved = split = 0
    stack = [(centers[i], groups[i], beta_m, 0, z_ranges_m[i]) for i in range(len(groups))][::-1]
    while stack:
        center, apples, beta, depth, z_range_m = stack.pop()
        fix = relocate_center(center, xyz[apples], beta_m, scene, z_range_m=z_range_m, seed=seed)
        if fix.feasible:
            moved += int(fix.moved)
            out.append(WorkZone(np.asarray(fix.center, dtype=np.float64), apples))
            continue
        if len(apples) == 1 or depth >= MAX_SPLIT_DEPTH:
            lost += [
                (int(a), "no free shoulder position within reach and lift range") for a in apples
            ]
            continue
        beta = beta * SPLIT_SHRINK
        sub = fit_zones(xyz[apples], beta, method="cover", seed=seed)
        split += 1
        for z in reversed(range(sub.k)):
            stack.append((sub.centers[z], apples[sub.members(z)], beta, depth + 1, z_range_m))
    return out, lost, moved, split


def home_zone(
    apple: int,
    xyz: np.ndarray,
    radius_m: np.ndarray,
    centers: np.ndarray,
    reach_m: float,
    scene: FclScene,
    arm_radius_m: float,
    stem_allowance_m: float,
    allowed: list[bool] | None = None,
) -> int:
    """The nearest (allowed) zone within ``reach_m`` whose arm approach to ``apple`` is
    clear, or -1 when there is none."""
    d = np.linalg.norm(centers - xyz[apple], axis=1)
    for z in np.argsort(d, kind="stable"):
        if d[z] > reach_m:
            return -1
        if allowed is not None and not allowed[z]:
            continue
        if reachable_from(
            centers[z],
            xyz[apple : apple + 1],
            radius_m[apple : apple + 1],
            scene,
            arm_radius_m=arm_radius_m,
            stem_allowance_m=stem_allowance_m,
        )[0]:
            return int(z)
    return -1


def assign_reach(
    xyz: np.ndarray,
    radius_m: np.ndarray,
    zones: list[WorkZone],
    beta_m: float,
    scene: FclScene,
    arm_radius_m: float,
    stem_allowance_m: float,
    orphans: Sequence[int] = (),
    reason: str = UNREACHED,
) -> tuple[list[WorkZone], list[tuple[int, str]], int]:
    """Keep each apple in a zone whose arm can reach it; offer the others, and any
    ``orphans`` given, to other zones; apples no zone takes are lost with ``reason``.
    Returns (zones, lost, apples reassigned)."""
    half = beta_m / 2.0 + 1e-9
    keep: list[list[int]] = [[] for _ in zones]
    orphans = [int(a) for a in orphans]
    for z, zone in enumerate(zones):
        ok = reachable_from(
            zone.center,
            xyz[zone.apples],
            radius_m[zone.apples],
            scene,
            arm_radius_m=arm_radius_m,
            stem_allowance_m=stem_allowance_m,
        )
        for a, good in zip(zone.apples, ok, strict=True):
            (keep[z] if good else orphans).append(int(a))
    centers = np.array([z.center for z in zones]).reshape(-1, 3)
    lost: list[tuple[int, str]] = []
    reassigned = 0
    for a in sorted(orphans):
        home = home_zone(a, xyz, radius_m, centers, half, scene, arm_radius_m, stem_allowance_m)
        if home < 0:
            lost.append((a, reason))
        else:
            keep[home].append(a)
            reassigned += 1
    result = [
        WorkZone(zone.center, np.array(sorted(keep[z]), dtype=np.int64))
        for z, zone in enumerate(zones)
        if keep[z]
    ]
    return result, lost, reassigned


def absorb_small_zones(
    xyz: np.ndarray,
    radius_m: np.ndarray,
    zones: list[WorkZone],
    beta_m: float,
    scene: FclScene,
    arm_radius_m: float,
    stem_allowance_m: float,
) -> tuple[list[WorkZone], int]:
    """Drop zones whose every apple another zone can pick (within ``beta/2`` and with a
    clear approach), smallest zones first; returns (zones, zones dropped)."""
    half = beta_m / 2.0 + 1e-9
    members = [list(map(int, z.apples)) for z in zones]
    centers = np.array([z.center for z in zones]).reshape(-1, 3)
    alive = [True] * len(zones)
    dropped = 0
    for z in sorted(range(len(zones)), key=lambda k: (len(members[k]), k)):
        moves: list[tuple[int, int]] = []
        for a in members[z]:
            home = home_zone(
                a,
                xyz,
                radius_m,
                centers,
                half,
                scene,
                arm_radius_m,
                stem_allowance_m,
                allowed=[alive[o] and o != z for o in range(len(zones))],
            )
            if home < 0:
                break
            moves.append((a, home))
        else:
            for a, home in moves:
                members[home].append(a)
            members[z] = []
            alive[z] = False
            dropped += 1
    kept = [
        WorkZone(zones[k].center, np.array(sorted(members[k]), dtype=np.int64))
        for k in range(len(zones))
        if alive[k]
    ]
    return kept, dropped
