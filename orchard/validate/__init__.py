"""Independent re-check of a written plan.

The validator reads only ``plan.json`` (through :mod:`orchard.plan_reader`, the
one reader of plan files) and the obstacle mesh written beside it, plus the robot
file of the plan's model. It shares no code with the planner's decisions: it has
its own sweep tests (python-fcl against the mesh) for shoulder moves and arm
approaches, its own coverage, reach, timing and safety rules.
"""

from orchard.validate.checker import (
    Report,
    check_plan,
    check_plan_folder,
    validate_plan,
    validate_plan_data,
)
from orchard.validate.findings import Finding

__all__ = [
    "Finding",
    "Report",
    "check_plan",
    "check_plan_folder",
    "validate_plan",
    "validate_plan_data",
]
