"""orchard: hierarchical, collision-aware harvest planning for apple-picking robots.

The flow: world -> zones -> moves -> routes -> plan -> validation. The public
API below covers what the ``orchard`` command does; each stage's own package
(``orchard.world``, ``orchard.zones``, ``orchard.collision``, ``orchard.tours``,
``orchard.fleet``, ``orchard.plan``, ``orchard.validate``) exposes more.
"""

from orchard._version import __version__
from orchard.errors import InputError, OrchardError, PlanningError
from orchard.fleet import Robot, list_robots, load_robot
from orchard.params import PlanParams
from orchard.plan.output import write_plan
from orchard.plan.pipeline import plan_trees, plan_world
from orchard.plan.results import Plan
from orchard.validate import Finding, validate_plan
from orchard.world import Tree, World, list_worlds, load_world
from orchard.zones import Zoning, fit_zones

__all__ = [
    "Finding",
    "InputError",
    "OrchardError",
    "Plan",
    "PlanParams",
    "PlanningError",
    "Robot",
    "Tree",
    "World",
    "Zoning",
    "__version__",
    "fit_zones",
    "list_robots",
    "list_worlds",
    "load_robot",
    "load_world",
    "plan_trees",
    "plan_world",
    "validate_plan",
    "write_plan",
]
