"""The ground's height (orchard.world.ground) and where it comes from
(orchard.world.terrain): hand-solved surfaces, the wood's feet, files, and the rule
that keeps level worlds flat."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from hedges import trellis

from orchard.errors import InputError
from orchard.world import load_world
from orchard.world.ground import FLAT, Ground
from orchard.world.terrain import (
    FOLLOW_SPAN_M,
    ground_of,
    load_ground_csv,
    wood_ground_points,
)
from orchard.world.tree import Tree


def test_flat_ground_is_zero_everywhere() -> None:
    assert FLAT.is_flat
    assert np.array_equal(FLAT.heights_m(np.array([[3.0, -2.0], [1e6, 5.0]])), [0.0, 0.0])


def test_one_point_is_a_level_ground_at_its_height() -> None:
    g = Ground(np.array([[1.0, 2.0, 0.7]]), "file")
    assert np.allclose(g.heights_m(np.array([[0.0, 0.0], [50.0, -9.0]])), 0.7)


def test_points_on_a_line_are_interpolated_along_it_and_kept_level_past_its_ends() -> None:
    g = Ground(np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 1.0], [20.0, 0.0, 1.5]]), "file")
    q = np.array([[5.0, 3.0], [15.0, -1.0], [-4.0, 0.0], [30.0, 0.0]])
    assert np.allclose(g.heights_m(q), [0.5, 1.25, 0.0, 1.5])


def test_a_plane_is_reproduced_exactly_inside_its_points() -> None:
    x, y = np.meshgrid(np.arange(0.0, 20.0, 2.5), np.arange(0.0, 14.0, 3.5))
    xy = np.column_stack([x.ravel(), y.ravel()])
    z = 0.1 * xy[:, 0] - 0.04 * xy[:, 1] + 3.0
    g = Ground(np.column_stack([xy, z]), "file")
    q = np.random.default_rng(3).uniform([0.0, 0.0], [17.5, 10.5], (200, 2))
    assert np.allclose(g.heights_m(q), 0.1 * q[:, 0] - 0.04 * q[:, 1] + 3.0, atol=1e-12)


def test_outside_its_points_the_ground_takes_the_nearest_point_of_their_outline() -> None:
    square = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 2.0], [4.0, 4.0, 2.0], [0.0, 4.0, 0.0]])
    g = Ground(square, "file")
    # due east of the east edge: that edge's height (2); south of the south edge, half-way
    # along it: 1; continuous across the outline
    assert np.allclose(g.heights_m(np.array([[9.0, 2.0], [2.0, -3.0]])), [2.0, 1.0])
    assert g.height_m(np.array([3.999999, 2.0])) == pytest.approx(
        g.height_m(np.array([4.000001, 2.0])), abs=1e-5
    )


def test_a_ground_pickles_to_the_same_heights() -> None:
    g = Ground(
        np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 1.0], [0.0, 5.0, -1.0], [5.0, 5.0, 0.5]]), "wood"
    )
    q = np.random.default_rng(0).uniform(-2, 7, (50, 2))
    back = pickle.loads(pickle.dumps(g))
    assert back.source == "wood" and np.array_equal(back.heights_m(q), g.heights_m(q))


def test_a_ground_refuses_points_that_are_not_finite() -> None:
    with pytest.raises(ValueError, match="finite"):
        Ground(np.array([[0.0, 0.0, np.nan]]))


def _sloped_hedge(length_m: float, slope: float) -> Tree:
    wood = trellis(length_m)
    v = wood.vertices.copy()
    v[:, 2] += slope * v[:, 0]
    rng = np.random.default_rng(1)
    x = rng.uniform(0.2, length_m - 0.2, 60)
    apples = np.column_stack([x, np.full(60, 0.2), rng.uniform(0.6, 2.8, 60) + slope * x])
    return Tree("t0", np.array([length_m / 2, 0.0, 0.0]), apples, 0.04, wood_vertices=v,
                wood_faces=wood.faces)  # fmt: skip


def test_a_hedges_ground_follows_its_posts_feet_and_skips_the_wires_between() -> None:
    tree = _sloped_hedge(12.0, 0.1)
    pts = wood_ground_points([tree], {"t0"})
    assert len(pts) >= 10
    # every point is a post's foot on the slope (z = 0.1 x), none a wire's 1 m up
    assert np.allclose(pts[:, 2], 0.1 * pts[:, 0], atol=0.01)


def test_a_hedges_bins_without_posts_are_dropped(tmp_path: Path) -> None:
    tree = _sloped_hedge(12.0, 0.1)
    # keep only posts every 3 m: the bins between hold wires only
    v, f = tree.wood_vertices, tree.wood_faces
    centroid_x = v[f].mean(axis=1)[:, 0]
    on_post = np.abs(centroid_x - np.round(centroid_x)) < 0.05
    keep = ~on_post | (np.round(centroid_x) % 3 == 0)
    sparse = Tree("t0", tree.base_xyz, tree.apple_xyz, 0.04, wood_vertices=v, wood_faces=f[keep])
    pts = wood_ground_points([sparse], {"t0"})
    assert np.allclose(pts[:, 2], 0.1 * pts[:, 0], atol=0.01)


def test_level_worlds_stay_flat() -> None:
    for name in ("demo", "paper-tree", "tall-spindle-block"):
        assert load_world(name).ground.is_flat


def test_trunks_cut_at_different_heights_do_not_make_a_slope() -> None:
    trees = []
    for k, cut in enumerate([0.0, 0.2, 0.3, 0.1]):
        tree = _sloped_hedge(2.0, 0.0)
        trees.append(
            Tree(f"t{k}", np.array([k * 3.0, 0.0, cut]), tree.apple_xyz + [k * 3.0, 0, 0], 0.04,
                 wood_vertices=tree.wood_vertices + [k * 3.0, 0, cut], wood_faces=tree.wood_faces)
        )  # fmt: skip
    from orchard.world.tree import World

    world = World("cut", tuple(trees))
    assert ground_of(world, "auto").is_flat  # they differ by 0.3 m, under FOLLOW_SPAN_M
    assert FOLLOW_SPAN_M == 0.5
    wood = ground_of(world, "wood")
    assert not wood.is_flat and np.allclose(wood.points_xyz[:, 2], [0.0, 0.2, 0.3, 0.1])
    assert ground_of(world, "flat").is_flat


def test_a_ground_is_never_put_above_its_apples() -> None:
    tree = _sloped_hedge(2.0, 0.0)
    lifted = tree.wood_vertices + [0, 0, 1.5]
    high = Tree("t0", np.array([1.0, 0.0, 1.5]), tree.apple_xyz, 0.04,
                wood_vertices=lifted, wood_faces=tree.wood_faces)  # fmt: skip
    (p,) = wood_ground_points([high])
    assert p[2] == pytest.approx(float(tree.apple_xyz[:, 2].min()) - 0.3)


def test_ground_points_from_a_csv(tmp_path: Path) -> None:
    csv = tmp_path / "g.csv"
    csv.write_text("id;X_cm;Y_cm;Z_cm\n1;0;0;25010\n2;1000;0;25110\n3;0;1000;25010\n",
                   encoding="utf-8")  # fmt: skip
    g = load_ground_csv(csv, units="cm", ground_z=25000.0)
    assert g.source == "file"
    assert g.height_m(np.array([5.0, 2.0])) == pytest.approx(0.1 + 0.5)


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("", "no ground points"),
        ("x,y\n1,2\n", "header needs one column each of x, y, z"),
        ("0,0,nan\n", "finite"),
        ("0,0,0\n0,20000,0\n", "span"),
        ("0,0,0\n1,1,500\n", "not an orchard"),
        ("0;0;0,5\n", "decimal comma"),
    ],
)
def test_bad_ground_csvs_are_refused_naming_the_file(
    tmp_path: Path, text: str, problem: str
) -> None:
    csv = tmp_path / "ground.csv"
    csv.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=problem) as err:
        load_ground_csv(csv)
    assert "ground.csv" in str(err.value)


@pytest.mark.parametrize(
    ("top", "problem"),
    [
        ('ground = "hills"', "ground must be one of auto, wood, flat or a table, got 'hills'"),
        ("ground = 3", "ground must be a string or a table, got 3"),
        ('[ground]\nunits = "cm"', "[ground] needs csv"),
        ('[ground]\ncsv = "nowhere.csv"', "[ground] csv file not found"),
        ('[ground]\ncsv = "g.csv"\nslope = 2', "unknown key(s) 'slope' in [ground]"),
    ],
)
def test_bad_ground_keys_are_refused_naming_the_world_file(
    tmp_path: Path, top: str, problem: str
) -> None:
    (tmp_path / "g.csv").write_text("0,0,0\n", encoding="utf-8")
    path = tmp_path / "w.toml"
    path.write_text(f'name = "w"\n{top}\n[tree]\npreset = "paper-tree"\n', encoding="utf-8")
    with pytest.raises(InputError) as err:
        load_world(str(path))
    assert problem in str(err.value) and "w.toml" in str(err.value)


def test_max_slope_bounds_every_height_difference() -> None:
    rng = np.random.default_rng(8)
    pts = np.column_stack([rng.uniform(-5, 5, (60, 2)), rng.normal(0.0, 0.4, 60)])
    for ground in (
        Ground(pts, "file"),
        Ground(np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 1.0], [3.0, 0.0, 1.0]]), "file"),
        Ground(),
    ):
        q = rng.uniform(-7, 7, (300, 2))
        z = ground.heights_m(q)
        d = np.hypot(*(q[:, None, :] - q[None, :, :]).transpose(2, 0, 1))
        dz = np.abs(z[:, None] - z[None, :])
        assert np.all(dz <= ground.max_slope() * d + 1e-9)
    plane = Ground(np.column_stack([pts[:, :2], 0.3 * pts[:, 0] - 0.4 * pts[:, 1]]), "file")
    assert abs(plane.max_slope() - 0.5) < 1e-9
    assert Ground().max_slope() == 0.0
