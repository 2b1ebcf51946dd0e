"""All pictures of a plan, from the plan dict and its wood (the obstacle mesh, or the
world's trees one by one: :mod:`orchard.report.wood`).

``write_pictures`` makes the set that ``orchard plan`` writes next to plan.json;
``draw_tree_from_folder`` serves ``orchard show PLAN_DIR --tree ID`` for any
plan folder.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import trimesh

from orchard.obstacle_file import read_layout
from orchard.plan_reader import plan_obstacles_file, read_plan, read_plan_obstacles
from orchard.report.draw_data import PlanIndex, default_tree, index_plan
from orchard.report.gantt import draw_gantt
from orchard.report.scene import write_scene_glb
from orchard.report.topview import draw_top_view
from orchard.report.treeview import draw_tree_view
from orchard.report.wood import PieceWood, Wood, as_wood

TOP_VIEW = "top_view.png"
GANTT = "gantt.png"
SCENE = "scene.glb"


def tree_picture_name(tree_id: str) -> str:
    """File name of one tree's picture: ``tree_<id>.png``."""
    return f"tree_{tree_id}.png"


def write_pictures(
    plan: Mapping[str, Any],
    obstacles: Wood | trimesh.Trimesh,
    out_dir: str | Path,
    *,
    tree_id: str | None = None,
    index: PlanIndex | None = None,
) -> list[Path]:
    """Write top_view.png, tree_<id>.png, gantt.png and scene.glb into ``out_dir``.

    ``obstacles`` is the obstacle mesh or any :class:`~orchard.report.wood.Wood`;
    ``index`` the plan's :func:`index_plan` if the caller has it (then ``plan`` is
    read only for what the index does not hold). ``tree_id`` defaults to the tree with
    the most zones. Returns the paths written."""
    out = Path(out_dir)
    index = index if index is not None else index_plan(plan)
    obstacles = as_wood(obstacles)
    return [
        *write_drawings(plan, obstacles, out, tree_id=tree_id, index=index),
        write_scene_glb(plan, obstacles, out / SCENE, index=index),
    ]


def write_drawings(
    plan: Mapping[str, Any],
    obstacles: Wood | trimesh.Trimesh,
    out_dir: str | Path,
    *,
    tree_id: str | None = None,
    index: PlanIndex | None = None,
    gantt: bool = True,
) -> list[Path]:
    """The PNGs of :func:`write_pictures` (top view, tree, Gantt chart, the last left out
    with ``gantt=False``): the pictures drawn with matplotlib, without the 3D scene."""
    out = Path(out_dir)
    index = index if index is not None else index_plan(plan)
    obstacles = as_wood(obstacles)
    tree = tree_id if tree_id is not None else default_tree(index)
    drawn = [
        draw_top_view(plan, out / TOP_VIEW, index=index),
        draw_tree_view(plan, obstacles, tree, out / tree_picture_name(tree), index=index),
    ]
    return [*drawn, draw_gantt(plan, out / GANTT, index=index)] if gantt else drawn


# The one reader of plan folders (orchard.plan_reader), under the names report exports.
load_plan = read_plan
load_plan_obstacles = read_plan_obstacles


def draw_tree_from_folder(plan_dir: Path, tree_id: str, out: str | None) -> Path:
    """Draw tree ``tree_id`` of the plan in ``plan_dir`` to ``out``
    (default ``plan_dir/tree_<id>.png``). Unknown trees raise InputError listing valid ids."""
    plan = load_plan(plan_dir)
    index = index_plan(plan)
    index.tree_index(tree_id)  # fail on a bad id before loading a big mesh
    target = Path(out) if out is not None else Path(plan_dir) / tree_picture_name(tree_id)
    # a file with per-tree pieces gives the tree its own piece, read alone
    layout = read_layout(plan_obstacles_file(plan_dir, plan))
    if layout is not None and layout.has_pieces and tree_id in layout.names:
        return draw_tree_view(plan, PieceWood(layout), tree_id, target, index=index)
    obstacles = load_plan_obstacles(plan_dir, plan)
    return draw_tree_view(plan, obstacles, tree_id, target, index=index)
