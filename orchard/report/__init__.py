"""Reports of a plan: text summaries, progress, pictures and the 3D scene.

The names are imported on first use (PEP 562): ``orchard.report.progress`` and
``orchard.report.summary`` do not load matplotlib, the pictures do.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from orchard._lazy import lazy_attributes

if TYPE_CHECKING:
    from orchard.report.pictures import (
        draw_tree_from_folder,
        load_plan,
        load_plan_obstacles,
        write_pictures,
    )
    from orchard.report.progress import ProgressPrinter
    from orchard.report.summary import summary_markdown, summary_text

_WHERE = {
    "draw_tree_from_folder": "orchard.report.pictures",
    "load_plan": "orchard.report.pictures",
    "load_plan_obstacles": "orchard.report.pictures",
    "write_pictures": "orchard.report.pictures",
    "ProgressPrinter": "orchard.report.progress",
    "summary_markdown": "orchard.report.summary",
    "summary_text": "orchard.report.summary",
}


__getattr__ = lazy_attributes(__name__, _WHERE, globals())


__all__ = [
    "ProgressPrinter",
    "draw_tree_from_folder",
    "load_plan",
    "load_plan_obstacles",
    "summary_markdown",
    "summary_text",
    "write_pictures",
]
