"""A hedge given whole, as one tree from files, is a row of its own: worked from its two
aisles, never through its trellis, and validated clean."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hedges import trellis

from orchard.errors import InputError
from orchard.fleet import load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import load_world
from orchard.world.given import DEFAULT_ROW_SPACING_M
from orchard.world.row_shape import row_like

LENGTH_M = 6.0


def _hedge_files(
    folder: Path, length_m: float = LENGTH_M, n: int = 160, degrees: float = 0.0
) -> None:
    """Apples along y = 0 (CSV, metres) and posts every metre with two wires (OBJ),
    turned by ``degrees`` about the z axis through (0, 0) and moved 300 m east, 200 m
    north when ``degrees`` is not 0."""
    rng = np.random.default_rng(8)
    wood = trellis(length_m)
    xyz = np.column_stack(
        [rng.uniform(0.2, length_m - 0.2, n), rng.normal(0, 0.25, n), rng.uniform(0.6, 2.8, n)]
    )
    xyz[:, 1] = np.where(np.abs(xyz[:, 1]) < 0.07, np.copysign(0.07, xyz[:, 1]), xyz[:, 1])
    if degrees:
        turn = trimesh.transformations.rotation_matrix(np.radians(degrees), [0, 0, 1])
        turn[:3, 3] = [300.0, 200.0, 0.0]
        wood.apply_transform(turn)
        xyz = trimesh.transform_points(xyz, turn)
    wood.export(folder / "wood.obj")
    rows = [f"{p[0]:.4f},{p[1]:.4f},{p[2]:.4f}" for p in xyz]
    (folder / "apples.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")


def _toml(folder: Path, top: str = "") -> Path:
    path = folder / "hedge.toml"
    path.write_text(
        f'name = "hedge"\n{top}[tree]\napples_csv = "apples.csv"\nwood_mesh = "wood.obj"\n',
        encoding="utf-8",
    )
    return path


def _stays_on_its_side(plan) -> None:  # type: ignore[no-untyped-def]
    """No shoulder move of a tree side crosses its row's line (a shoulder may reach just
    past it: 0.15 m), in the frame of the rows."""
    rows = {t.id: r.y_m for r in plan.world.rows for t in plan.world.trees if t.id in r.tree_ids}
    frame = plan.world.frame
    for tree_plan in plan.trees:
        for side in tree_plan.sides:
            for move in side.moves:
                path = move.path if frame is None else frame.to_frame(move.path)
                y = path[:, 1] - rows[tree_plan.tree]
                slack = 0.15 + 1e-9
                assert np.all(y <= slack) if side.side == "south" else np.all(y >= -slack)


def test_a_hedge_given_whole_is_a_row_of_its_own(tmp_path: Path) -> None:
    _hedge_files(tmp_path)
    world = load_world(str(_toml(tmp_path)))
    (tree,) = world.trees
    assert row_like(tree) and tree.row == 0
    (row,) = world.rows
    assert row.tree_ids == (tree.id,)
    assert row.y_m == pytest.approx(0.0, abs=0.05)  # through the posts
    assert row.x_start_m <= tree.apple_xyz[:, 0].min() and row.x_end_m >= tree.apple_xyz[:, 0].max()
    assert world.row_spacing_m == DEFAULT_ROW_SPACING_M and world.tree_spacing_m == 0.0
    wider = load_world(str(_toml(tmp_path, "row_spacing_m = 4.2\nheadland_m = 6.0\n")))
    assert wider.row_spacing_m == 4.2 and wider.headland_m == 6.0


def test_a_hedge_is_worked_from_its_aisles_and_validates_clean(tmp_path: Path) -> None:
    _hedge_files(tmp_path)
    world = load_world(str(_toml(tmp_path)))
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    sides = {z.side for z in plan.trees[0].zones}
    assert sides == {"south", "north"}
    _stays_on_its_side(plan)
    out = write_plan(plan, tmp_path / "out")
    assert validate_plan(out) == []


def test_row_spacing_is_refused_for_a_tree_that_is_no_row(tmp_path: Path) -> None:
    _hedge_files(tmp_path, length_m=2.0, n=60)  # 2 m long: a tree, not a row
    with pytest.raises(InputError, match="applies to rows only"):
        load_world(str(_toml(tmp_path, "row_spacing_m = 3.5\n")))
    assert load_world(str(_toml(tmp_path))).rows == ()


def _hedge_block(folder: Path, step_xy: tuple[float, float], degrees: float = 0.0) -> Path:
    """Two hedges (:func:`_hedge_files`), one per ``[[tree]]`` row, hedge ``r`` moved by
    ``r * step_xy``; the world TOML."""
    lines = ['name = "hedges"']
    for r in range(2):
        sub = folder / f"h{r}"
        sub.mkdir()
        _hedge_files(sub, degrees=degrees)
        dx, dy = r * step_xy[0], r * step_xy[1]
        csv = (sub / "apples.csv").read_text(encoding="utf-8").splitlines()
        moved = [csv[0]] + [
            f"{float(x) + dx:.4f},{float(y) + dy:.4f},{z}"
            for x, y, z in (line.split(",") for line in csv[1:])
        ]
        (sub / "apples.csv").write_text("\n".join(moved) + "\n", encoding="utf-8")
        mesh = trimesh.load(sub / "wood.obj", process=False)
        mesh.apply_translation([dx, dy, 0.0])
        mesh.export(sub / "wood.obj")
        lines += ["[[tree]]", f"row = {r}", f'apples_csv = "h{r}/apples.csv"',
                  f'wood_mesh = "h{r}/wood.obj"']  # fmt: skip
    path = folder / "hedges.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_hedges_given_whole_as_rows_of_a_block_are_worked_from_their_aisles(
    tmp_path: Path,
) -> None:
    path = _hedge_block(tmp_path, (0.0, 3.5))
    world = load_world(str(path))
    assert world.tree_spacing_m == 0.0 and len(world.rows) == 2
    for row, tree in zip(world.rows, world.trees, strict=True):  # each row its tree's length
        assert (
            row.x_start_m <= tree.apple_xyz[:, 0].min()
            and row.x_end_m >= tree.apple_xyz[:, 0].max()
        )
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    _stays_on_its_side(plan)
    out = write_plan(plan, tmp_path / "out")
    assert validate_plan(out) == []


def test_a_scan_of_two_hedges_in_one_file_is_cut_into_its_rows(tmp_path: Path) -> None:
    _hedge_files(tmp_path)
    csv = (tmp_path / "apples.csv").read_text(encoding="utf-8").splitlines()
    second = [
        ",".join([x, f"{float(y) + 3.5:.4f}", z]) for x, y, z in (ln.split(",") for ln in csv[1:])
    ]
    (tmp_path / "apples.csv").write_text("\n".join(csv + second) + "\n", encoding="utf-8")
    mesh = trimesh.load(tmp_path / "wood.obj", process=False)
    other = mesh.copy()
    other.apply_translation([0.0, 3.5, 0.0])
    trimesh.util.concatenate([mesh, other]).export(tmp_path / "wood.obj")
    world = load_world(str(_toml(tmp_path)))
    assert [t.id for t in world.trees] == ["t0-r0", "t0-r1"] and len(world.rows) == 2
    assert world.row_spacing_m == pytest.approx(3.5)
    for row, tree in zip(world.rows, world.trees, strict=True):
        assert np.all(np.abs(tree.apple_xyz[:, 1] - row.y_m) < 1.0)  # its own apples
        assert np.all(np.abs(tree.wood_vertices[:, 1] - row.y_m) < 0.1)  # its own posts
    assert sum(t.n_apples for t in world.trees) == 2 * 160
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    _stays_on_its_side(plan)
    assert validate_plan(write_plan(plan, tmp_path / "out")) == []


def test_apples_in_parts_that_are_no_rows_stand_free() -> None:
    """Two 2 m clumps of apples 3 m apart across y are not rows: one free tree."""
    from orchard.world.given import given_tree_world, rows_in
    from orchard.world.tree import Tree

    rng = np.random.default_rng(1)
    xyz = np.vstack(
        [rng.uniform([0, 0, 1], [2, 0.5, 2], (40, 3)), rng.uniform([0, 3, 1], [2, 3.5, 2], (40, 3))]
    )
    tree = Tree(
        id="t0",
        base_xyz=np.array([1.0, 1.75, 0.0]),
        apple_xyz=xyz,
        apple_radius_m=np.full(80, 0.035),
    )
    assert rows_in(tree) is None and given_tree_world("clumps", tree) is None


def test_a_hedge_scanned_with_its_ground_keeps_its_row_line_among_its_apples(
    tmp_path: Path,
) -> None:
    """Wood whose lowest part is a ground plane off to one side (a scan with its
    ground): the row's line runs through the apples, not through the plane."""
    _hedge_files(tmp_path)
    mesh = trimesh.load(tmp_path / "wood.obj", process=False)
    ground = trimesh.creation.box([20.0, 20.0, 0.02])
    ground.apply_translation([3.0, 5.0, -0.01])
    trimesh.util.concatenate([mesh, ground]).export(tmp_path / "wood.obj")
    world = load_world(str(_toml(tmp_path)))
    (row,) = world.rows
    assert abs(row.y_m) < 0.1  # the apples' median, not the plane's 5 m
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams())
    assert {z.side for z in plan.trees[0].zones} == {"south", "north"}
    assert plan.metrics.unreachable == 0


@pytest.mark.parametrize("degrees", [90.0, -35.0])
def test_a_hedge_turned_from_x_is_a_row_of_its_own_in_its_frame(
    tmp_path: Path, degrees: float
) -> None:
    """The hedge along y (a row scanned north-south) or at -35 degrees, far from the
    origin: a row of its own in its row frame, worked from its aisles, its apples kept
    where they were given, and valid (no move crosses its line between its ends)."""
    _hedge_files(tmp_path, degrees=degrees)
    world = load_world(str(_toml(tmp_path)))
    assert world.frame is not None
    assert (world.frame.heading_deg - degrees + 90.0) % 180.0 - 90.0 == pytest.approx(0.0, abs=1.0)
    (tree,) = world.trees
    given = np.loadtxt(tmp_path / "apples.csv", delimiter=",", skiprows=1)
    assert np.array_equal(tree.apple_xyz, given)
    (row,) = world.rows
    inner = world.frame.to_frame(tree.apple_xyz)
    assert np.all(np.abs(inner[:, 1] - row.y_m) < 1.0)  # the row's line runs along them
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    assert {z.side for z in plan.trees[0].zones} == {"south", "north"}
    _stays_on_its_side(plan)
    assert validate_plan(write_plan(plan, tmp_path / "out")) == []


def test_hedges_along_y_given_as_rows_of_a_block_are_planted_in_their_frame(
    tmp_path: Path,
) -> None:
    """Two hedges running north-south, one per [[tree]] row, 3.5 m apart east-west:
    rows of their frame (the hedges' apple lines give it), worked from their aisles."""
    # row 1 west of row 0: the rows' numbers grow northwards in their frame
    path = _hedge_block(tmp_path, (-3.5, 0.0), degrees=90.0)
    world = load_world(str(path))
    assert world.frame is not None and world.frame.heading_deg == pytest.approx(90.0, abs=1.0)
    assert world.tree_spacing_m == 0.0 and len(world.rows) == 2
    assert world.row_spacing_m == pytest.approx(3.5, abs=0.05)
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    _stays_on_its_side(plan)
    assert validate_plan(write_plan(plan, tmp_path / "out")) == []


def test_a_scan_of_three_rows_about_as_wide_as_long_is_cut_in_the_frame_of_its_aisles() -> None:
    """Three 10 m rows 3.5 m apart, 25 degrees south of east, in one set of apples: their
    line runs along neither the rows nor across them (the block is nearly square), so
    the rows' direction comes from the empty strips between them."""
    from orchard.world.given import given_tree_world
    from orchard.world.row_shape import gaps_heading_deg
    from orchard.world.tree import Tree

    rng = np.random.default_rng(4)
    a = np.radians(-25.0)
    parts = []
    for r in range(3):
        along, across = rng.uniform(0, 10, 150), rng.normal(0, 0.2, 150) + 3.5 * r
        parts.append(np.column_stack([
            700_000 + along * np.cos(a) - across * np.sin(a),
            4_100_000 + along * np.sin(a) + across * np.cos(a),
            rng.uniform(0.8, 2.6, 150),
        ]))  # fmt: skip
    xyz = np.vstack(parts)
    tree = Tree("t0", np.array([700_005.0, 4_100_003.0, 0.0]), xyz, np.full(len(xyz), 0.04))
    assert gaps_heading_deg(xyz[:, :2]) == pytest.approx(-25.0, abs=0.5)
    world = given_tree_world("block", tree)
    assert world is not None and world.frame is not None
    assert [t.id for t in world.trees] == ["t0-r0", "t0-r1", "t0-r2"]
    assert world.row_spacing_m == pytest.approx(3.5, abs=0.1)
    assert sum(t.n_apples for t in world.trees) == 450
