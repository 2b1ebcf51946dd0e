"""Independent re-check of a written plan.

The validator reads only ``plan.json`` (through :mod:`orchard.plan_reader`, the
one reader of plan files) and the obstacle mesh written beside it, plus the robot
file of the plan's model. It shares no code with the planner's decisions: it has
its own sweep tests (python-fcl against the mesh, piece by piece:
:mod:`orchard.validate.wood`) for shoulder moves and arm approaches, its own
coverage, reach, timing and safety rules.

The names are imported on first use (PEP 562), so that an engine's worker, which
needs only :mod:`orchard.validate.queries`, does not import the rest.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from orchard._lazy import lazy_attributes

if TYPE_CHECKING:
    from orchard.validate.checker import (
        Report,
        check_plan,
        check_plan_folder,
        validate_plan,
        validate_plan_data,
    )
    from orchard.validate.findings import Finding

_WHERE = {
    "Finding": "orchard.validate.findings",
    "Report": "orchard.validate.checker",
    "check_plan": "orchard.validate.checker",
    "check_plan_folder": "orchard.validate.checker",
    "validate_plan": "orchard.validate.checker",
    "validate_plan_data": "orchard.validate.checker",
}


__getattr__ = lazy_attributes(__name__, _WHERE, globals())


__all__ = [
    "Finding",
    "Report",
    "check_plan",
    "check_plan_folder",
    "validate_plan",
    "validate_plan_data",
]
