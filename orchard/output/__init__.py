"""Writing a plan folder: the plan file, the obstacle mesh, the summary and the pictures
(:func:`write_plan`), and the rules for output folders (:mod:`orchard.output.folder`).

It stands above ``plan`` and ``report``: it reads the finished :class:`Plan` and uses the
report's summary and pictures; neither of them imports it.
"""

from orchard.output.plan_folder import write_plan

__all__ = ["write_plan"]
