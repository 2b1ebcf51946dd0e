"""Fixtures of the picture tests: synthetic plans of the demo world and a stick-tree grid."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import trimesh
from report_plans import grid_world, synthetic_plan

from orchard.world import load_world, obstacles_mesh, write_obstacles


@pytest.fixture(scope="session")
def demo() -> tuple[dict[str, Any], trimesh.Trimesh]:
    world = load_world("demo")
    return synthetic_plan(world, n_robots=2), obstacles_mesh(world)


@pytest.fixture(scope="session")
def grid() -> tuple[dict[str, Any], trimesh.Trimesh]:
    """40 stick trees in 4 rows, 16 robots: the big-block layout in small."""
    world = grid_world(4, 10, apples=6)
    return synthetic_plan(world, n_robots=16), obstacles_mesh(world)


@pytest.fixture(scope="session")
def demo_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A plan folder like `orchard plan` writes: plan.json and obstacles.ply."""
    world = load_world("demo")
    out = tmp_path_factory.mktemp("demo_plan")
    (out / "plan.json").write_text(json.dumps(synthetic_plan(world, n_robots=2)))
    write_obstacles(world, out / "obstacles.ply")
    return out
