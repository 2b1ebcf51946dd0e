"""A block of scanned trees, each from its own files, in rows: loaded, planned by a
fleet and validated."""

from __future__ import annotations

import json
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
from orchard.world.loaders import tree_from_files

ROW_SPACING_M = 3.5
TREE_SPACING_M = 1.0


def _write_tree(
    folder: Path, name: str, x: float, y: float, seed: int, mesh_type: str = "ply"
) -> None:
    """A tall-spindle tree moved to (x, y), written as a user's files: a CSV of apples
    in centimetres and its wood as a mesh in centimetres (trimesh writes PLY in single
    precision: map coordinates need another type)."""
    tree = grow_tree("tall-spindle", seed=seed, tree_id=name, n_apples=40)
    shift = np.array([x, y, 0.0])
    mesh = wood_mesh(tree)
    mesh.apply_translation(shift)
    mesh.apply_scale(100.0)
    mesh.export(folder / f"{name}.{mesh_type}")
    rows = [f"{p[0]:.3f},{p[1]:.3f},{p[2]:.3f}" for p in (tree.apple_xyz + shift) * 100.0]
    (folder / f"{name}.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")


def _block(
    folder: Path,
    rows: int = 2,
    per_row: int = 3,
    jitter: float = 0.03,
    row_ys: list[float] | None = None,
) -> Path:
    """``rows`` rows ``ROW_SPACING_M`` apart, or one row at each of ``row_ys``."""
    rng = np.random.default_rng(4)
    lines = ['name = "scanned"']
    ys = row_ys if row_ys is not None else [r * ROW_SPACING_M for r in range(rows)]
    for r, row_y in enumerate(ys):
        for j in range(per_row):
            name = f"r{r}t{j}"
            x = j * TREE_SPACING_M + rng.uniform(-jitter, jitter)
            y = row_y + rng.uniform(-jitter, jitter)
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


def test_row_numbers_are_labels_put_in_order(tmp_path: Path) -> None:
    # rows numbered from 1 (or with a number left out) are rows 0, 1, ... in their order
    path = _block(tmp_path, rows=2, per_row=2)
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace("row = 1", "row = 3").replace("row = 0", "row = 1"), "utf-8")
    world = load_world(str(path))
    assert [r.tree_ids for r in world.rows] == [("r0t0", "r0t1"), ("r1t0", "r1t1")]
    assert [t.row for t in world.trees] == [0, 0, 1, 1]


def test_an_apple_in_two_trees_files_is_refused(tmp_path: Path) -> None:
    # segmented scans overlap at their seams: the same apple in both trees' CSVs
    path = _block(tmp_path, rows=1, per_row=2)
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace('name = "scanned"', 'name = "scanned"\nrow_spacing_m = 3.5'))
    shared = (tmp_path / "r0t1.csv").read_text(encoding="utf-8").splitlines()[5]
    with (tmp_path / "r0t0.csv").open("a", encoding="utf-8") as f:
        f.write(shared + "\n")
    with pytest.raises(InputError, match=r"of tree 'r0t0' and apple .* are one apple"):
        load_world(str(path))


def test_rows_that_are_not_rows_are_refused(tmp_path: Path) -> None:
    _block(tmp_path, rows=2, per_row=2)  # the CSVs the worlds below name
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


def test_rows_at_uneven_gaps_keep_their_lines_and_are_worked_from_their_own_aisles(
    tmp_path: Path,
) -> None:
    # a wider tractor aisle between rows 1 and 2 (4.6 m against 3.5 m): every row keeps
    # its own line; aisles lie half-way between rows and 1.75 m outside the outer rows
    path = _block(tmp_path, per_row=2, row_ys=[0.0, 3.5, 8.1, 11.6])
    world = load_world(str(path))
    lines = [r.y_m for r in world.rows]
    assert world.row_spacing_m == pytest.approx(3.5, abs=0.05)
    assert lines == pytest.approx([0.0, 3.5, 8.1, 11.6], abs=0.03)
    aisles = [lines[0] - world.row_spacing_m / 2, *np.add(lines[1:], lines[:-1]) / 2]
    aisles.append(lines[-1] + world.row_spacing_m / 2)
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0
    bases = [step.base_xy[1] for route in plan.routes for step in route.steps]
    # each base stands on an aisle line, whatever its tree's offset from its row's line
    assert all(min(abs(b - a) for a in aisles) < 1e-9 for b in bases)
    assert {int(np.argmin([abs(b - a) for a in aisles])) for b in bases} == {0, 1, 2, 3, 4}
    out = write_plan(plan, tmp_path / "out")
    assert validate_plan(out) == []
    saved = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert [r["y_m"] for r in saved["world"]["rows"]] == pytest.approx(lines, abs=1e-6)


def test_a_staggered_planting_is_worked_from_the_aisles_centre_lines(tmp_path: Path) -> None:
    # trees up to 0.3 m either side of their row's line: the bases drive on the aisles'
    # centre lines, not 1.75 m from each tree (which put them 1.15 m from the next row)
    world = load_world(str(_block(tmp_path, rows=3, per_row=3, jitter=0.3)))
    spacing, lines = world.row_spacing_m, [r.y_m for r in world.rows]
    aisles = [lines[0] - spacing / 2, *[y + spacing / 2 for y in lines]]
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    bases = [step.base_xy[1] for route in plan.routes for step in route.steps]
    assert all(min(abs(b - a) for a in aisles) < 1e-9 for b in bases)
    assert validate_plan(write_plan(plan, tmp_path / "out")) == []


def test_rows_within_a_tenth_of_the_spacing_are_put_on_an_even_grid(tmp_path: Path) -> None:
    world = load_world(str(_block(tmp_path, per_row=2, row_ys=[0.0, 3.5, 7.3])))  # 3.5, 3.8
    spacing = world.row_spacing_m
    assert [r.y_m for r in world.rows] == pytest.approx([0.0, spacing, 2 * spacing], abs=0.03)


def test_rows_too_close_or_out_of_order_are_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"rows 1 and 2 stand 1\.\d\d m apart .* no aisle"):
        load_world(str(_block(tmp_path, per_row=2, row_ys=[0.0, 3.5, 5.0, 8.5])))
    with pytest.raises(InputError, match="rows must be numbered by increasing y"):
        load_world(str(_block(tmp_path, per_row=2, row_ys=[0.0, 7.0, 3.5, 10.5])))


def _slanted_block(folder: Path, degrees: float, rows: int = 2, per_row: int = 3) -> Path:
    """The rows of :func:`_block`, turned by ``degrees`` about a point in map coordinates
    (5,000 km east of the origin)."""
    a = np.radians(degrees)
    origin = np.array([5_000_000.0, 300.0])
    lines = ['name = "slanted"']
    for r in range(rows):
        for j in range(per_row):
            q = np.array([j * TREE_SPACING_M, r * ROW_SPACING_M])
            x, y = origin + np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ q
            _write_tree(folder, f"r{r}t{j}", x, y, seed=10 * r + j, mesh_type="obj")
            lines += ["[[tree]]", f'id = "r{r}t{j}"', f"row = {r}", f'apples_csv = "r{r}t{j}.csv"',
                      f'wood_mesh = "r{r}t{j}.obj"', 'units = "cm"']  # fmt: skip
    path = folder / "slanted.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_rows_at_an_angle_are_planted_in_their_frame_and_validate_clean(tmp_path: Path) -> None:
    """Two rows 30 degrees from the x axis, in map coordinates: planned in their row
    frame; the plan keeps every apple where it was given, its rows' ends lie on the
    trees' line, and it validates clean (no move crosses a row)."""
    world = load_world(str(_slanted_block(tmp_path, 30.0)))
    # (the rows' apples give the direction: 3 bases a row, the centres of the trees'
    # lowest wood a few cm off the line, would give it 1.8 degrees off)
    assert world.frame is not None and world.frame.heading_deg == pytest.approx(30.0, abs=0.5)
    assert [r.tree_ids for r in world.rows] == [("r0t0", "r0t1", "r0t2"), ("r1t0", "r1t1", "r1t2")]
    assert world.row_spacing_m == pytest.approx(ROW_SPACING_M, abs=0.05)
    assert world.tree_spacing_m == pytest.approx(TREE_SPACING_M, abs=0.06)
    given = tree_from_files("r1t2", apples_csv=str(tmp_path / "r1t2.csv"), units="cm").apple_xyz
    assert np.array_equal(world.tree("r1t2").apple_xyz, given)  # as given, not turned back
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=2))
    assert plan.metrics.unreachable == 0 and plan.world is world
    out = write_plan(plan, tmp_path / "out")
    data = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert data["world"]["row_frame"]["heading_deg"] == pytest.approx(30.0, abs=0.5)
    xyz = {a["id"]: a["xyz"] for a in data["apples"]}
    assert np.allclose([xyz[f"r1t2-a{i}"] for i in range(len(given))], given, rtol=0, atol=1e-9)
    bases = {t["id"]: np.array(t["base"][:2]) for t in data["world"]["tree_list"]}
    for row in data["world"]["rows"]:
        start, end = np.array(row["start_xy"]), np.array(row["end_xy"])
        u = (end - start) / np.linalg.norm(end - start)
        for j in range(3):  # each tree of the row lies on its line
            off = bases[f"r{row['index']}t{j}"] - start
            assert abs(off[0] * u[1] - off[1] * u[0]) < 0.1
    assert validate_plan(out) == []


def test_a_single_row_at_an_angle_is_planted_in_its_frame(tmp_path: Path) -> None:
    lines = ["row_spacing_m = 3.5"]
    for j in range(4):
        x, y = 1.5 * j * np.cos(np.radians(30)), 1.5 * j * np.sin(np.radians(30))
        _write_tree(tmp_path, f"t{j}", x, y, seed=j)
        lines += ["[[tree]]", "row = 0", f'apples_csv = "t{j}.csv"', f'wood_mesh = "t{j}.ply"']
        lines += ['units = "cm"']
    path = tmp_path / "slanted.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    world = load_world(str(path))
    assert world.frame is not None and world.frame.heading_deg == pytest.approx(30.0, abs=2.0)
    assert world.tree_spacing_m == pytest.approx(1.5, abs=0.05)


def test_trees_on_no_line_are_refused(tmp_path: Path) -> None:
    """A row zig-zagging 2 m either side of a line 30 degrees from x is no row along x
    nor in the frame of that line: refused, naming the tree off its row's line."""
    lines = ["row_spacing_m = 3.5"]
    for j in range(4):
        along, across = 1.5 * j, 2.0 * (-1) ** j
        a = np.radians(30)
        x = along * np.cos(a) - across * np.sin(a)
        y = along * np.sin(a) + across * np.cos(a)
        _write_tree(tmp_path, f"t{j}", x, y, seed=j)
        lines += ["[[tree]]", "row = 0", f'apples_csv = "t{j}.csv"', f'wood_mesh = "t{j}.ply"']
        lines += ['units = "cm"']
    path = tmp_path / "zigzag.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    refused = r"zigzag\.toml: .*tree 't\d' stands .* m from row 0's line"
    with pytest.raises(InputError, match=refused):
        load_world(str(path))


def test_trees_scattered_about_rows_along_x_are_not_turned(tmp_path: Path) -> None:
    """Trunks up to 15 cm off their rows' lines along x (rows drifting 0.3 m): the rows
    stay along x, since no turn straightens them by half."""
    world = load_world(str(_block(tmp_path, rows=2, per_row=6, jitter=0.15)))
    assert world.frame is None and len(world.rows) == 2


def _row_at(folder: Path, xs: list[float]) -> Path:
    lines = ['name = "irregular"', "row_spacing_m = 3.5"]
    for j, x in enumerate(xs):
        _write_tree(folder, f"t{j}", x, 0.0, seed=j)
        lines += ["[[tree]]", f'id = "t{j}"', "row = 0", f'apples_csv = "t{j}.csv"',
                  f'wood_mesh = "t{j}.ply"', 'units = "cm"']  # fmt: skip
    path = folder / "row.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_an_irregular_row_with_a_replanted_tree_plans_as_given(tmp_path: Path) -> None:
    """Trees 1.1, 0.5 and 1.3 m apart (a young tree planted in a gap): planted as given,
    every apple picked, valid."""
    world = load_world(str(_row_at(tmp_path, [0.0, 1.1, 1.6, 2.9])))
    assert world.tree_spacing_m == pytest.approx(1.1, abs=0.01)
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(fleet=1))
    assert plan.metrics.unreachable == 0
    assert validate_plan(write_plan(plan, tmp_path / "out")) == []


def test_a_tree_given_twice_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"trees 't1' and 't2' of row 0 stand 0.10 m apart"):
        load_world(str(_row_at(tmp_path, [0.0, 1.0, 1.1, 2.0])))


def test_a_given_row_spacing_the_rows_do_not_have_is_refused(tmp_path: Path) -> None:
    path = _block(tmp_path, rows=2, per_row=2)
    path.write_text("row_spacing_m = 3.0\n" + path.read_text(encoding="utf-8"), encoding="utf-8")
    with pytest.raises(InputError, match=r"row_spacing_m is 3 m, but the rows' .* stand 3.4"):
        load_world(str(path))


def test_an_error_in_a_block_names_the_tree(tmp_path: Path) -> None:
    path = _block(tmp_path, rows=1, per_row=2)
    text = path.read_text(encoding="utf-8").replace('"r0t1.csv"', '"nowhere.csv"')
    path.write_text("row_spacing_m = 3.5\n" + text, encoding="utf-8")
    with pytest.raises(InputError, match=r"\[\[tree\]\] 2 \('r0t1'\) apples_csv file not found"):
        load_world(str(path))
