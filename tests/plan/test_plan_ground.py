"""A row on a slope: the lift and carry heights are above the ground under the
shoulder, so the upper apples of the row's high end stay reachable; the plan says its
ground and validates clean."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hedges import trellis

from orchard.export.timeline import read_timeline
from orchard.fleet import load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import load_world
from orchard.world.ground import Ground

LENGTH_M = 6.0
SLOPE = 0.3  # 1.8 m from end to end: a hillside row


def _files(folder: Path) -> None:
    """A hedge along x rising ``SLOPE``: apples 0.6-2.8 m above the ground under them,
    posts every metre and two wires (OBJ), and the ground surveyed every 2 m (CSV)."""
    rng = np.random.default_rng(5)
    wood = trellis(LENGTH_M)
    v = wood.vertices.copy()
    v[:, 2] += SLOPE * v[:, 0]
    wood.vertices = v
    n = 120
    x = rng.uniform(0.2, LENGTH_M - 0.2, n)
    y = rng.normal(0, 0.25, n)
    y = np.where(np.abs(y) < 0.07, np.copysign(0.07, y), y)
    z = rng.uniform(0.6, 2.8, n) + SLOPE * x
    wood.export(folder / "wood.obj")
    rows = [f"{a:.4f},{b:.4f},{c:.4f}" for a, b, c in zip(x, y, z, strict=True)]
    (folder / "apples.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")
    gx, gy = np.meshgrid(np.arange(-6.0, LENGTH_M + 7.0, 2.0), np.arange(-4.0, 4.1, 2.0))
    ground = [
        f"{a:.3f},{b:.3f},{SLOPE * a:.4f}" for a, b in zip(gx.ravel(), gy.ravel(), strict=True)
    ]
    (folder / "ground.csv").write_text("x,y,z\n" + "\n".join(ground) + "\n", encoding="utf-8")


def _world(folder: Path, ground: str):  # type: ignore[no-untyped-def]
    path = folder / f"row-{ground.split()[0]}.toml"
    path.write_text(
        f'name = "hillside"\n{ground}\n[tree]\napples_csv = "apples.csv"\nwood_mesh = "wood.obj"\n',
        encoding="utf-8",
    )
    return load_world(str(path))


def _heights(plan, ground: Ground) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """Zone centres' and drive points' heights above the ground."""
    centres = np.array([z.center for t in plan.trees for z in t.zones])
    paths = np.vstack([s.move.path for r in plan.routes for s in r.steps])
    return centres[:, 2] - ground.heights_m(centres), paths[:, 2] - ground.heights_m(paths)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("hillside")
    _files(path)
    return path


@pytest.mark.parametrize("ground", ['ground = "auto"', '[ground]\ncsv = "ground.csv"'])
def test_a_hillside_row_is_picked_whole_from_the_ground_under_it(
    folder: Path, tmp_path: Path, ground: str
) -> None:
    world = _world(folder, ground)
    assert not world.ground.is_flat
    assert world.ground.source == ("wood" if "auto" in ground else "file")
    robot = load_robot("ur5-lift")
    plan = plan_world(world, robot, PlanParams(seed=2))
    assert plan.metrics.unreachable == 0
    centres, path = _heights(plan, world.ground)
    lo = max(robot.lift_min_m, robot.swept_radius_m)
    assert centres.min() >= lo - 1e-9 and centres.max() <= robot.lift_max_m + 1e-9
    # the robots start and drive at carry height above the ground, not above z = 0
    depot = np.array([r.depot for r in plan.routes])
    assert np.allclose(depot[:, 2] - world.ground.heights_m(depot), 1.2, atol=1e-9)
    assert path.min() >= lo - 1e-9
    write_plan(plan, tmp_path / "out")
    data = json.loads((tmp_path / "out" / "plan.json").read_text(encoding="utf-8"))
    assert data["world"]["ground"]["source"] == world.ground.source
    assert len(data["world"]["ground"]["points_xyz"]) == len(world.ground.points_xyz)
    assert data["robots"][0]["lift_max_m"] == robot.lift_max_m
    assert "ground" in (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert validate_plan(tmp_path / "out") == []
    # the exports draw the base on that ground
    base = read_timeline(tmp_path / "out").robots[0].base.xyz
    assert np.allclose(base[:, 2], world.ground.heights_m(base), atol=1e-9)
    assert np.ptp(base[:, 2]) > 1.0


def test_the_same_row_on_a_flat_ground_loses_its_high_ends_upper_apples(folder: Path) -> None:
    world = _world(folder, 'ground = "flat"')
    assert world.ground.is_flat
    plan = plan_world(world, load_robot("ur5-lift"), PlanParams(seed=2))
    high = [a for t in plan.trees for a, _ in t.unreachable]
    assert len(high) > 0
    tree = world.trees[0]
    assert tree.apple_xyz[high, 2].min() > 3.5  # above the lift's reach over z = 0


def test_the_papers_zoning_keeps_each_zone_in_the_lift_range_of_its_own_ground(
    folder: Path, tmp_path: Path
) -> None:
    world = _world(folder, 'ground = "auto"')
    robot = load_robot("ur5-lift")
    plan = plan_world(world, robot, PlanParams(seed=2, zoning="hopp"))
    flat = plan_world(_world(folder, 'ground = "flat"'), robot, PlanParams(seed=2, zoning="hopp"))
    assert plan.metrics.unreachable < flat.metrics.unreachable
    centres, _ = _heights(plan, world.ground)
    assert centres.min() >= robot.lift_min_m - 1e-9 and centres.max() <= robot.lift_max_m + 1e-9
    write_plan(plan, tmp_path / "out")
    assert validate_plan(tmp_path / "out") == []


def test_a_block_on_a_hill_stands_on_its_trees_bases(tmp_path: Path) -> None:
    """Two rows of three scanned trees on a hill rising 15 % along the rows and 20 %
    across them: the ground runs through the trees' bases (a TIN), every zone's
    shoulder is in the lift range above it, and the plan validates clean."""
    from orchard.world import grow_tree, wood_mesh

    lines = ['name = "hill"', "row_spacing_m = 3.5"]
    for r in range(2):
        for j in range(3):
            tree = grow_tree("tall-spindle", seed=10 * r + j, tree_id=f"r{r}t{j}", n_apples=30)
            shift = np.array([j * 1.0, r * 3.5, 0.15 * j + 0.2 * 3.5 * r])
            mesh = wood_mesh(tree)
            mesh.apply_translation(shift)
            mesh.export(tmp_path / f"r{r}t{j}.ply")
            rows = [f"{p[0]:.4f},{p[1]:.4f},{p[2]:.4f}" for p in tree.apple_xyz + shift]
            (tmp_path / f"r{r}t{j}.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n")
            lines += ["[[tree]]", f'id = "r{r}t{j}"', f"row = {r}",
                      f'apples_csv = "r{r}t{j}.csv"', f'wood_mesh = "r{r}t{j}.ply"']  # fmt: skip
    path = tmp_path / "hill.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    world = load_world(str(path))
    assert world.ground.source == "wood" and len(world.ground.points_xyz) == 6
    bases = np.array([t.base_xyz for t in world.trees])
    assert np.allclose(world.ground.heights_m(bases), bases[:, 2], atol=1e-9)
    robot = load_robot("ur5-lift")
    plan = plan_world(world, robot, PlanParams(fleet=2))
    centres, _ = _heights(plan, world.ground)
    lo = max(robot.lift_min_m, robot.swept_radius_m)
    assert centres.min() >= lo - 1e-9 and centres.max() <= robot.lift_max_m + 1e-9
    assert validate_plan(write_plan(plan, tmp_path / "out")) == []
