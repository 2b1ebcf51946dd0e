"""Fleet: robot models, the aisle network, the multi-robot split, schedules and safety.

The names are imported on first use (PEP 562), as in :mod:`orchard.world`: a pool or
Dask worker planning trees needs the robot model and the aisle layout, not the split,
the schedules or ``scipy.optimize`` (0.1 s of the fork server's start).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from orchard._lazy import lazy_attributes

if TYPE_CHECKING:
    from orchard.fleet.bounds import makespan_lower_bound
    from orchard.fleet.layout import AisleLayout, AislePoint, headland_depots
    from orchard.fleet.robot import Robot
    from orchard.fleet.robot_file import list_robots, load_robot
    from orchard.fleet.safety import Conflict, find_conflicts
    from orchard.fleet.schedule import schedule_routes
    from orchard.fleet.split import FleetPlan, split_work
    from orchard.fleet.timeline import Step, Timeline
    from orchard.fleet.travel import drive_length_matrix, drive_lengths, drive_path
    from orchard.fleet.work import WorkUnit

_WHERE = {
    "makespan_lower_bound": "bounds",
    "AisleLayout": "layout",
    "AislePoint": "layout",
    "headland_depots": "layout",
    "Robot": "robot",
    "list_robots": "robot_file",
    "load_robot": "robot_file",
    "Conflict": "safety",
    "find_conflicts": "safety",
    "schedule_routes": "schedule",
    "FleetPlan": "split",
    "split_work": "split",
    "Step": "timeline",
    "Timeline": "timeline",
    "drive_length_matrix": "travel",
    "drive_lengths": "travel",
    "drive_path": "travel",
    "WorkUnit": "work",
}

__getattr__ = lazy_attributes(
    __name__, {k: f"orchard.fleet.{m}" for k, m in _WHERE.items()}, globals()
)

__all__ = [
    "AisleLayout",
    "AislePoint",
    "Conflict",
    "FleetPlan",
    "Robot",
    "Step",
    "Timeline",
    "WorkUnit",
    "drive_length_matrix",
    "drive_lengths",
    "drive_path",
    "find_conflicts",
    "headland_depots",
    "list_robots",
    "load_robot",
    "makespan_lower_bound",
    "schedule_routes",
    "split_work",
]
