"""A tiny hand-built plan for the field tests: one row of two stick trees, two robots."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from orchard.fleet.robot import Robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.world import Row, Tree, World

APPLE_RADIUS_M = np.array([0.04])


def _tree(tree_id: str, x: float, apples: np.ndarray) -> Tree:
    base = np.array([x, 0.0, 0.0])
    p0 = base + np.array([[0.0, 0.0, 0.0]])
    p1 = base + np.array([[0.0, 0.0, 2.4]])
    return Tree(tree_id, base, base + apples, APPLE_RADIUS_M, p0, p1, np.array([0.05]), row=0)


def two_trees() -> World:
    """Trees t0 (x = 0) and t1 (x = 3), four apples each, two south and two north of the row,
    far enough apart that every apple is its own zone."""
    apples = np.array([[-0.3, -0.4, 1.0], [0.3, -0.4, 2.2], [-0.3, 0.4, 1.0], [0.3, 0.4, 2.2]])
    trees = (_tree("t0", 0.0, apples), _tree("t1", 3.0, apples))
    return World("two-trees", trees, (Row(0, 0.0, 0.0, 3.0, ("t0", "t1")),), 3.5, 3.0, 5.0)


@dataclass(frozen=True)
class Written:
    folder: Path
    world: World
    data: dict[str, Any]


def write_two_trees(folder: Path, robot: Robot, seed: int = 0) -> Written:
    world = two_trees()
    plan = plan_world(world, robot, PlanParams(fleet=2, seed=seed))
    write_plan(plan, folder, pictures=False)
    return Written(folder, world, json.loads((folder / "plan.json").read_text(encoding="utf-8")))


def events_file(path: Path, events: list[dict[str, Any]]) -> Path:
    path.write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
    return path
