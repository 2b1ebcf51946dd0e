"""Every shoulder position and arm approach a plan uses, confirmed exactly with FCL.

The reach oracle's answers are exact for capsules and conservative for meshes, so
confirmation should change nothing; it is the guarantee that the plan's zones are
what FCL, the same library the validator trusts, calls clear. A position FCL finds
in wood gives its apples back; an apple whose approach FCL finds blocked is offered
to the other confirmed zones within reach (nearest first) and otherwise becomes
unreachable with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchard.collision import FclScene, reachable_from
from orchard.reach.zone_fix import WorkZone, home_zone

BLOCKED_BY_FCL = "arm approach blocked by wood (exact check) from every zone within reach"


@dataclass(frozen=True, eq=False)
class Confirmed:
    zones: list[WorkZone]
    lost: list[tuple[int, str]]
    rejected: int  # positions or approaches the exact check refused


def confirm_zones(
    zones: list[WorkZone],
    xyz: np.ndarray,
    radius_m: np.ndarray,
    scene: FclScene,
    *,
    reach_m: float,
    arm_radius_m: float,
    stop_m: float,
) -> Confirmed:
    """Zones whose every position and approach FCL confirms (see the module docstring)."""
    kept: list[WorkZone] = []
    orphans: list[int] = []
    rejected = 0
    for zone in zones:
        if not scene.point_free(zone.center):
            orphans += [int(a) for a in zone.apples]
            rejected += 1
            continue
        ok = reachable_from(
            zone.center,
            xyz[zone.apples],
            radius_m[zone.apples],
            scene,
            arm_radius_m=arm_radius_m,
            stem_allowance_m=stop_m,
        )
        rejected += int((~ok).sum())
        orphans += [int(a) for a in zone.apples[~ok]]
        if ok.any():
            kept.append(WorkZone(zone.center, zone.apples[ok]))
    lost: list[tuple[int, str]] = []
    if orphans:
        centers = np.array([z.center for z in kept]).reshape(-1, 3)
        extra: list[list[int]] = [[] for _ in kept]
        for a in sorted(orphans):
            home = home_zone(a, xyz, radius_m, centers, reach_m + 1e-9, scene, arm_radius_m, stop_m)
            if home < 0:
                lost.append((a, BLOCKED_BY_FCL))
            else:
                extra[home].append(a)
        kept = [
            WorkZone(z.center, np.sort(np.concatenate([z.apples, extra[k]]).astype(np.int64)))
            for k, z in enumerate(kept)
        ]
    return Confirmed(kept, lost, rejected)
