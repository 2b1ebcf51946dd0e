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

from orchard.collision import FclScene
from orchard.reach.zone_fix import WorkZone, assign_reach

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
    free = [scene.point_free(z.center) for z in zones]
    kept = [z for z, ok in zip(zones, free, strict=True) if ok]
    homeless = sorted(int(a) for z, ok in zip(zones, free, strict=True) if not ok for a in z.apples)
    confirmed, lost, reassigned = assign_reach(
        xyz,
        radius_m,
        kept,
        2.0 * reach_m,
        scene,
        arm_radius_m,
        stop_m,
        orphans=homeless,
        reason=BLOCKED_BY_FCL,
    )
    # refused: positions in wood, and approaches FCL found blocked (reassigned or lost)
    rejected = (len(zones) - len(kept)) + reassigned + len(lost) - len(homeless)
    return Confirmed(confirmed, lost, rejected)
