"""The good plan the validator tests mutate: stick trees in two rows, two robots."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_json
from orchard.world import Row, Tree, World, write_obstacles


@dataclass(frozen=True, eq=False)
class GoodPlan:
    """The plan folder (plan.json + obstacles.ply), its world, its JSON data (deep-copy
    before changing it) and its obstacle mesh."""

    folder: Path
    world: World
    data: dict[str, Any]
    mesh: trimesh.Trimesh


ROW_SPACING_M = 3.5
TREE_SPACING_M = 2.5  # wide enough that the two robots never work near each other
TRUNK_TOP_M = 2.8


def block(rows: int = 2, per_row: int = 3, apples: int = 10, seed: int = 5) -> World:
    """Trunk plus two side branches per tree; tree ``t{row * per_row + j}``."""
    rng = np.random.default_rng(seed)
    trees, row_list = [], []
    for r in range(rows):
        ids = []
        for j in range(per_row):
            base = np.array([j * TREE_SPACING_M, r * ROW_SPACING_M, 0.0])
            p0 = base + np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.8]])
            p1 = base + np.array([[0.0, 0.0, TRUNK_TOP_M], [0.4, 0.3, 1.5], [-0.4, -0.3, 2.2]])
            fruit = base + rng.uniform([-0.4, -0.4, 0.6], [0.4, 0.4, 2.6], size=(apples, 3))
            tid = f"t{r * per_row + j}"
            radii = np.array([0.05, 0.02, 0.02])
            trees.append(Tree(tid, base, fruit, np.array([0.04]), p0, p1, radii, row=r))
            ids.append(tid)
        row_list.append(Row(r, r * ROW_SPACING_M, 0.0, (per_row - 1) * TREE_SPACING_M, tuple(ids)))
    return World("sticks", tuple(trees), tuple(row_list), ROW_SPACING_M, TREE_SPACING_M, 5.0)


def write_good_plan(world: World, robot: Robot, folder: Path) -> Path:
    """plan.json (two robots) and obstacles.ply of ``world`` in ``folder``."""
    plan = plan_world(world, robot, PlanParams(fleet=2))
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "plan.json").write_text(plan_json(plan), encoding="utf-8")
    write_obstacles(world, folder / "obstacles.ply")
    return folder
