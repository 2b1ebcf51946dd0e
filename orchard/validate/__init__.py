"""Independent re-check of a written plan.

The validator reads only ``plan.json`` and the obstacle mesh written beside
it. It shares no code with the planner's decisions: it has its own sweep test
(python-fcl against the mesh), its own coverage, timing and safety rules.
"""

from orchard.validate.checker import Finding, validate_plan, validate_plan_data

__all__ = ["Finding", "validate_plan", "validate_plan_data"]
