"""Timelines: what each robot does when (the result of scheduling, read by checkers)."""

from __future__ import annotations

from dataclasses import dataclass

from orchard.fleet.layout import AislePoint


@dataclass(frozen=True)
class Step:
    """One unit of a robot's route: drive there, then work (``xy``: base position;
    ``shoulder_xy``: the unit's shoulder points, when it has them)."""

    unit: int
    unit_id: str
    tree: str
    xy: tuple[float, float]
    drive_start_s: float
    drive_end_s: float
    work_start_s: float
    work_end_s: float
    drive_m: float
    shoulder_xy: tuple[tuple[float, float], ...] = ()


@dataclass(frozen=True)
class Timeline:
    """A robot's steps in order, from its depot."""

    robot: int
    depot: AislePoint
    steps: tuple[Step, ...]

    @property
    def finish_s(self) -> float:
        return self.steps[-1].work_end_s if self.steps else 0.0

    @property
    def wait_s(self) -> float:
        """Total time spent waiting for other robots (standing still, not working)."""
        ends = [0.0] + [s.work_end_s for s in self.steps[:-1]]
        return float(sum(s.drive_start_s - e for s, e in zip(self.steps, ends, strict=True)))

    @property
    def drive_m(self) -> float:
        return float(sum(s.drive_m for s in self.steps))

    def leave_s(self, i: int) -> float:
        """When the base leaves step ``i``'s spot: next drive start, or the end of work."""
        return (
            self.steps[i + 1].drive_start_s if i + 1 < len(self.steps) else self.steps[i].work_end_s
        )
