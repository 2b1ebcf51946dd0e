"""Robot models: what one harvesting robot can reach and how fast it moves."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Robot:
    """One harvesting robot (one arm on a shoulder carried by a base).

    The arm's workspace is a ball of diameter ``beta_m = 2 * reach_m`` centred
    at the shoulder. The shoulder is a sphere of ``shoulder_radius_m`` that the
    planner keeps ``clearance_m`` away from wood. The base drives along aisles
    only; ``lift_min_m``..``lift_max_m`` is the shoulder height range.
    """

    name: str
    reach_m: float = 0.85
    arm_speed_m_s: float = 0.5
    pick_s: float = 3.0
    arm_radius_m: float = 0.04
    shoulder_radius_m: float = 0.08
    shoulder_speed_m_s: float = 0.3
    clearance_m: float = 0.02
    lift_min_m: float = 0.3
    lift_max_m: float = 3.5
    base_length_m: float = 1.6
    base_width_m: float = 1.0
    drive_speed_m_s: float = 1.0
    side: str = "both"  # "left", "right" or "both": which side of the base the arm works on
    safety_distance_m: float = 2.0

    @property
    def beta_m(self) -> float:
        return 2.0 * self.reach_m

    @property
    def swept_radius_m(self) -> float:
        """Radius of the sphere swept along shoulder moves: body plus clearance."""
        return self.shoulder_radius_m + self.clearance_m
