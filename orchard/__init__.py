"""orchard: hierarchical, collision-aware harvest planning for apple-picking robots.

The flow: world -> zones -> moves -> routes -> plan -> validation. The public
API below covers what the ``orchard`` command does; each stage's own package
(``orchard.world``, ``orchard.zones``, ``orchard.collision``, ``orchard.tours``,
``orchard.fleet``, ``orchard.plan``, ``orchard.validate``) exposes more.
"""

__version__ = "0.1.0"

from orchard.errors import InputError, OrchardError, PlanningError  # noqa: E402
from orchard.fleet import Robot, list_robots, load_robot  # noqa: E402
from orchard.params import PlanParams  # noqa: E402
from orchard.plan.output import write_plan  # noqa: E402
from orchard.plan.pipeline import plan_trees, plan_world  # noqa: E402
from orchard.plan.results import Plan  # noqa: E402
from orchard.validate import Finding, validate_plan  # noqa: E402
from orchard.world import Tree, World, list_worlds, load_world  # noqa: E402
from orchard.zones import Zoning, fit_zones  # noqa: E402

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
