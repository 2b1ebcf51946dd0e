"""A block of scanned trees, each from its own files, in rows: loaded, planned by a
fleet and validated."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.fleet import load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import grow_tree, load_world, wood_mesh

ROW_SPACING_M = 3.5
TREE_SPACING_M = 1.0


def _write_tree(folder: Path, name: str, x: float, y: float, seed: int) -> None:
    """A tall-spindle tree moved to (x, y), written as a user's files: a CSV of apples
    in centimetres and its wood as a PLY mesh in centimetres."""
    tree = grow_tree("tall-spindle", seed=seed, tree_id=name, n_apples=40)
    shift = np.array([x, y, 0.0])
    mesh = wood_mesh(tree)
    mesh.apply_translation(shift)
    mesh.apply_scale(100.0)
    mesh.export(folder / f"{name}.ply")
    rows = [f"{p[0]:.3f},{p[1]:.3f},{p[2]:.3f}" for p in (tree.apple_xyz + shift) * 100.0]
    (folder / f"{name}.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")


def _block(folder: Path, rows: int = 2, per_row: int = 3, jitter: float = 0.03) -> Path:
    rng = np.random.default_rng(4)
    lines = ['name = "scanned"']
    for r in range(rows):
        for j in range(per_row):
            name = f"r{r}t{j}"
            x = j * TREE_SPACING_M + rng.uniform(-jitter, jitter)
            y = r * ROW_SPACING_M + rng.uniform(-jitter, jitter)
            _write_tree(folder, name, x, y, seed=10 * r + j)
            lines += [
                "[[tree]]", f'id = "{name}"', f"row = {r}", f'apples_csv = "{name}.csv"',
                f'wood_mesh = "{name}.ply"', 'units = "cm"',
            ]  # fmt: skip
    path = folder / "block.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_scanned_trees_in_rows_are_a_block_a_fleet_plans(tmp_path: Path) -> None:
    world = load_world(str(_block(tmp_path)))
    assert [r.tree_ids for r in world.rows] == [("r0t0", "r0t1", "r0t2"), ("r1t0", "r1t1", "r1t2")]
    assert world.row_spacing_m == pytest.approx(ROW_SPACING_M, abs=0.05)
    assert world.tree_spacing_m == pytest.approx(TREE_SPACING_M, abs=0.06)
    assert [t.row for t in world.trees] == [0, 0, 0, 1, 1, 1]
    robot = replace(load_robot("ur5-lift"), setup_s=3.0)
    plan = plan_world(world, robot, PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    assert len(plan.routes) == 2 and all(r.steps for r in plan.routes)
    out = write_plan(plan, tmp_path / "out")
    assert validate_plan(out) == []  # among others: no move crosses a tree row


def test_rows_that_are_not_rows_are_refused(tmp_path: Path) -> None:
    path = _block(tmp_path, rows=2, per_row=2)
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace("row = 1", "row = 2"), encoding="utf-8")
    with pytest.raises(InputError, match=r"rows must be numbered 0, 1, 2"):
        load_world(str(path))
    one_row = tmp_path / "one.toml"
    one_row.write_text(
        '[[tree]]\nrow = 0\napples_csv = "r0t0.csv"\nunits = "cm"\n'
        '[[tree]]\nrow = 0\napples_csv = "r0t1.csv"\nunits = "cm"\n',
        encoding="utf-8",
    )
    with pytest.raises(InputError, match="a single row needs row_spacing_m"):
        load_world(str(one_row))
    procedural = tmp_path / "proc.toml"
    procedural.write_text('[[tree]]\nrow = 0\nform = "wide"\n', encoding="utf-8")
    with pytest.raises(InputError, match="trees in rows come from files"):
        load_world(str(procedural))


def test_rows_not_along_x_are_refused_with_their_angle(tmp_path: Path) -> None:
    """Four trees on a line 30 degrees from the x axis: the message says by how much
    to rotate."""
    lines = ["row_spacing_m = 3.5"]
    for j in range(4):
        x, y = 1.5 * j * np.cos(np.radians(30)), 1.5 * j * np.sin(np.radians(30))
        _write_tree(tmp_path, f"t{j}", x, y, seed=j)
        lines += ["[[tree]]", "row = 0", f'apples_csv = "t{j}.csv"', f'wood_mesh = "t{j}.ply"']
        lines += ['units = "cm"']
    path = tmp_path / "slanted.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(
        InputError, match=r"30\.0 degrees from the x axis: rotate the data by -30\.0"
    ):
        load_world(str(path))
