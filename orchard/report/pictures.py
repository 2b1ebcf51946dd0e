"""All pictures of a plan, from the plan dict and the obstacle mesh only.

``write_pictures`` makes the set that ``orchard plan`` writes next to plan.json;
``draw_tree_from_folder`` serves ``orchard show PLAN_DIR --tree ID`` for any
plan folder.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import trimesh

from orchard.errors import InputError
from orchard.report.draw_data import default_tree, index_plan
from orchard.report.gantt import draw_gantt
from orchard.report.scene import write_scene_glb
from orchard.report.topview import draw_top_view
from orchard.report.treeview import draw_tree_view
from orchard.world.export import read_obstacles

TOP_VIEW = "top_view.png"
GANTT = "gantt.png"
SCENE = "scene.glb"
DEFAULT_OBSTACLES = "obstacles.ply"


def tree_picture_name(tree_id: str) -> str:
    """File name of one tree's picture: ``tree_<id>.png``."""
    return f"tree_{tree_id}.png"


def write_pictures(
    plan: Mapping[str, Any],
    obstacles: trimesh.Trimesh,
    out_dir: str | Path,
    *,
    tree_id: str | None = None,
) -> list[Path]:
    """Write top_view.png, tree_<id>.png, gantt.png and scene.glb into ``out_dir``.

    ``tree_id`` defaults to the tree with the most zones. Returns the paths written."""
    out = Path(out_dir)
    index = index_plan(plan)
    tree = tree_id if tree_id is not None else default_tree(index)
    return [
        draw_top_view(plan, out / TOP_VIEW, index=index),
        draw_tree_view(plan, obstacles, tree, out / tree_picture_name(tree), index=index),
        draw_gantt(plan, out / GANTT, index=index),
        write_scene_glb(plan, obstacles, out / SCENE, index=index),
    ]


def load_plan(plan_dir: str | Path) -> dict[str, Any]:
    """``plan_dir/plan.json`` as a dict; InputError with the path if missing or malformed."""
    path = Path(plan_dir) / "plan.json"
    if not path.is_file():
        raise InputError("no plan here (plan.json is missing)", path)
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"cannot read plan: {exc}", path) from None
    if not isinstance(plan, dict):
        raise InputError(f"plan must be a JSON object, got {type(plan).__name__}", path)
    return plan


def load_plan_obstacles(plan_dir: str | Path, plan: Mapping[str, Any]) -> trimesh.Trimesh:
    """The obstacle mesh the plan names (``"obstacles"``, default obstacles.ply)."""
    path = Path(plan_dir) / str(plan.get("obstacles", DEFAULT_OBSTACLES))
    if not path.is_file():
        raise InputError("obstacle mesh named by the plan is missing", path)
    return read_obstacles(path)


def draw_tree_from_folder(plan_dir: Path, tree_id: str, out: str | None) -> Path:
    """Draw tree ``tree_id`` of the plan in ``plan_dir`` to ``out``
    (default ``plan_dir/tree_<id>.png``). Unknown trees raise InputError listing valid ids."""
    plan = load_plan(plan_dir)
    index = index_plan(plan)
    index.tree_index(tree_id)  # fail on a bad id before loading a big mesh
    obstacles = load_plan_obstacles(plan_dir, plan)
    target = Path(out) if out is not None else Path(plan_dir) / tree_picture_name(tree_id)
    return draw_tree_view(plan, obstacles, tree_id, target, index=index)
