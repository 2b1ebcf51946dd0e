"""orchard: hierarchical, collision-aware harvest planning for apple-picking robots.

The flow: world -> zones -> moves -> routes -> plan -> validation. The public
API below covers what the ``orchard`` command does; each stage's own package
(``orchard.world``, ``orchard.zones``, ``orchard.collision``, ``orchard.tours``,
``orchard.fleet``, ``orchard.plan``, ``orchard.validate``) exposes more.

The names are imported on first use (PEP 562), so that ``import orchard.cli``
stays light: the command handles Ctrl-C (one line, exit 130) from its first
moment instead of dying inside a heavy import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from orchard._lazy import lazy_attributes
from orchard._version import __version__
from orchard.errors import InputError, OrchardError, PlanningError

if TYPE_CHECKING:
    from orchard.fleet import Robot, list_robots, load_robot
    from orchard.output import write_plan
    from orchard.params import PlanParams
    from orchard.plan.pipeline import plan_trees, plan_world
    from orchard.plan.results import Plan
    from orchard.validate import Finding, validate_plan
    from orchard.world import Tree, World, list_worlds, load_world
    from orchard.zones import Zoning, fit_zones

_WHERE = {
    "Robot": "orchard.fleet",
    "list_robots": "orchard.fleet",
    "load_robot": "orchard.fleet",
    "PlanParams": "orchard.params",
    "write_plan": "orchard.output",
    "plan_trees": "orchard.plan.pipeline",
    "plan_world": "orchard.plan.pipeline",
    "Plan": "orchard.plan.results",
    "Finding": "orchard.validate",
    "validate_plan": "orchard.validate",
    "Tree": "orchard.world",
    "World": "orchard.world",
    "list_worlds": "orchard.world",
    "load_world": "orchard.world",
    "Zoning": "orchard.zones",
    "fit_zones": "orchard.zones",
}


__getattr__ = lazy_attributes(__name__, _WHERE, globals())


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
