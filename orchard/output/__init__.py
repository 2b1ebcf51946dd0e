"""Writing a plan folder: the plan file, the obstacle mesh, the summary and the pictures
(:func:`write_plan`), and the rules for output folders (:mod:`orchard.output.folder`).

It stands above ``plan`` and ``report``: it reads the finished :class:`Plan` and uses the
report's summary and pictures; neither of them imports it. ``write_plan`` is imported on
first use (PEP 562), so ``import orchard.output.folder`` does not load matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchard.output.plan_folder import write_plan


def __getattr__(name: str) -> Any:
    if name == "write_plan":
        from orchard.output.plan_folder import write_plan

        globals()[name] = write_plan
        return write_plan
    raise AttributeError(f"module 'orchard.output' has no attribute {name!r}")


__all__ = ["write_plan"]
