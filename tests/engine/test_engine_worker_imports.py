"""What a pool or Dask worker imports to run a tree task: no mesh library, no pictures."""

from __future__ import annotations

import subprocess
import sys

import pytest

import orchard.world


def test_a_worker_planning_trees_imports_neither_trimesh_nor_matplotlib():
    # nor the fleet split and schedules, nor scipy.optimize (0.07 s of the fork server's
    # start; a tree's ILPs import it when they run)
    names = ["trimesh", "matplotlib", "scipy.optimize", "orchard.fleet.split"]
    code = (
        "import sys, orchard.plan.tasks, orchard.engine.local\n"
        f"print(*[name in sys.modules for name in {names!r}])\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False"] * len(names)


def test_world_names_load_on_first_use():
    from orchard.world import Tree, tile_orchard

    assert tile_orchard.__module__ == "orchard.world.orchard"
    assert Tree is orchard.world.tree.Tree
    assert set(orchard.world.__all__) <= set(dir(orchard.world)) | set(orchard.world._WHERE)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = orchard.world.nope  # type: ignore[attr-defined]
