"""Fleet: robot models, the aisle network, the multi-robot split, schedules and safety."""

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
