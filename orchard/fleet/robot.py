"""Robot models: what one harvesting robot can reach and how fast it moves."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path

from orchard.errors import InputError

SIDES = ("left", "right", "both")

# Fields that may be zero (a shoulder on the ground, no clearance margin, no safety
# distance); every other number must be strictly positive.
_MAY_BE_ZERO = frozenset(
    {"clearance_m", "arm_clearance_m", "lift_min_m", "safety_distance_m", "setup_s"}
)

# Kept between the arm and the wood on top of its radius during every planned
# approach (not within the stem allowance at the apple): branches sway and the
# platform settles, and a picking arm brushing a branch loses the fruit or bends
# the branch. A few centimetres, the same order as the shoulder's clearance; an
# assumption, no published figure.
DEFAULT_ARM_CLEARANCE_M = 0.01
# No harvesting robot comes near these (a value beyond one is usually another unit: a
# reach of 850 is millimetres); each is ten times or more the catalog robot's figure.
PLAUSIBLE_MAX = {
    "reach_m": 5.0, "arm_speed_m_s": 10.0, "pick_s": 600.0, "arm_radius_m": 0.5,
    "arm_clearance_m": 0.5, "shoulder_radius_m": 1.0, "shoulder_speed_m_s": 10.0,
    "clearance_m": 1.0, "lift_min_m": 20.0, "lift_max_m": 20.0, "base_length_m": 20.0,
    "base_width_m": 10.0, "drive_speed_m_s": 30.0, "safety_distance_m": 100.0,
    "setup_s": 3600.0,
}  # fmt: skip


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
    arm_clearance_m: float = DEFAULT_ARM_CLEARANCE_M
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
    # Time to settle the platform and look at the canopy again at each new shoulder
    # position (zone), charged once per zone. None: the robot file does not say (counted
    # as 0, and the plan summary says so).
    setup_s: float | None = None

    @property
    def zone_setup_s(self) -> float:
        """Setup time charged per zone (0 when the robot file gives none)."""
        return 0.0 if self.setup_s is None else float(self.setup_s)

    @property
    def beta_m(self) -> float:
        return 2.0 * self.reach_m

    @property
    def swept_radius_m(self) -> float:
        """Radius of the sphere swept along shoulder moves: body plus clearance."""
        return self.shoulder_radius_m + self.clearance_m

    def validate(
        self, source: str | Path | None = None, keys: Mapping[str, str] | None = None
    ) -> Robot:
        """Check every value; return ``self`` or raise :class:`InputError`.

        Numbers must be finite and > 0 (``clearance_m``, ``lift_min_m``,
        ``safety_distance_m`` and ``setup_s`` may be 0; ``setup_s`` may be None) and at
        most :data:`PLAUSIBLE_MAX`,
        ``lift_min_m < lift_max_m`` and ``side`` one of ``left``, ``right``, ``both``.
        ``keys`` maps field names to the names used in messages (e.g. ``reach_m`` ->
        ``arm.reach_m`` for a TOML file).
        """
        label = dict(keys or {})

        def fail(name: str, problem: str) -> InputError:
            return InputError(f"{label.get(name, name)} {problem}", source)

        if not isinstance(self.name, str) or not self.name:
            raise fail("name", f"must be a non-empty string, got {self.name!r}")
        for f in fields(self):
            if f.name in ("name", "side"):
                continue
            value = getattr(self, f.name)
            if value is None and f.name == "setup_s":
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise fail(f.name, f"must be a number, got {value!r}")
            if not math.isfinite(value):
                raise fail(f.name, f"must be a finite number, got {value!r}")
            if f.name in _MAY_BE_ZERO:
                if value < 0:
                    raise fail(f.name, f"must be >= 0, got {value!r}")
            elif value <= 0:
                raise fail(f.name, f"must be > 0, got {value!r}")
            limit = PLAUSIBLE_MAX.get(f.name)
            if limit is not None and value > limit:
                raise fail(
                    f.name,
                    f"must be at most {limit:g} for any harvesting robot, got {value!r} "
                    "(lengths in metres, speeds in m/s, times in seconds)",
                )
        if self.lift_min_m >= self.lift_max_m:
            raise fail(
                "lift_min_m",
                f"must be below {label.get('lift_max_m', 'lift_max_m')}, "
                f"got {self.lift_min_m!r} >= {self.lift_max_m!r}",
            )
        if self.side not in SIDES:
            raise fail("side", f"must be one of {', '.join(SIDES)}, got {self.side!r}")
        return self
