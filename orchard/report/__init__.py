"""Reports of a plan: text summaries, progress, pictures and the 3D scene."""

from orchard.report.pictures import (
    draw_tree_from_folder,
    load_plan,
    load_plan_obstacles,
    write_pictures,
)
from orchard.report.progress import ProgressPrinter
from orchard.report.summary import summary_markdown, summary_text

__all__ = [
    "ProgressPrinter",
    "draw_tree_from_folder",
    "load_plan",
    "load_plan_obstacles",
    "summary_markdown",
    "summary_text",
    "write_pictures",
]
