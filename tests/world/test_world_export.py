from pathlib import Path

import numpy as np
import pytest
import trimesh

from orchard.errors import InputError
from orchard.world import (
    apples_mesh,
    capsule_mesh_arrays,
    grow_tree,
    obstacles_mesh,
    single_tree_world,
    tile_orchard,
    wood_mesh,
    write_obstacles,
)
from orchard.world.export import RINGS, SECTORS

CAPSULES = [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.07),
    ((0.1, 0.2, 0.3), (0.6, -0.1, 0.5), 0.02),
    ((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), 0.05),  # a sphere
    ((0.0, 0.0, 0.0), (-1.0, 0.0, 0.0), 0.01),  # along -x
]


def _distance_to_axis(x: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    d = p1 - p0
    L2 = float(d @ d)
    t = np.clip((x - p0) @ d / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(x))
    return np.linalg.norm(x - (p0 + t[:, None] * d), axis=1)


@pytest.mark.parametrize(("p0", "p1", "r"), CAPSULES)
def test_each_capsule_mesh_is_watertight_and_inscribed_in_the_capsule(p0, p1, r) -> None:
    """The exported wood lies inside the planning geometry: every vertex on the capsule's
    surface, and random points inside the mesh inside the capsule."""
    p0, p1 = np.asarray(p0), np.asarray(p1)
    v, f = capsule_mesh_arrays(p0[None], p1[None], np.array([r]))
    mesh = trimesh.Trimesh(v, f, process=False)
    assert len(f) == 4 * RINGS * SECTORS
    mesh.merge_vertices()
    # a zero-length capsule (a sphere) has a band of zero-area faces between its two
    # equator rings, which coincide
    mesh.update_faces(mesh.nondegenerate_faces())
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert mesh.is_convex
    assert np.allclose(_distance_to_axis(v, p0, p1), r, rtol=0, atol=1e-12)
    axis = p0 + np.linspace(0, 1, 11)[:, None] * (p1 - p0)
    assert mesh.contains(axis).all()
    rng = np.random.default_rng(1)
    lo, hi = mesh.bounds
    pts = rng.uniform(lo, hi, size=(20000, 3))
    inside = mesh.contains(pts)
    assert inside.sum() > 100
    assert np.all(_distance_to_axis(pts[inside], p0, p1) <= r * (1 + 1e-9))
    true_volume = np.pi * r**2 * np.linalg.norm(p1 - p0) + 4 / 3 * np.pi * r**3
    assert 0.75 * true_volume < mesh.volume < true_volume


def test_tree_meshes_have_one_shell_per_capsule_and_per_apple() -> None:
    tree = grow_tree("tall-spindle", seed=0)
    wood = wood_mesh(tree)
    assert len(wood.faces) == len(tree.branch_p0) * 4 * RINGS * SECTORS
    assert wood.bounds[0][2] < 0.0 and wood.bounds[1][2] > 2.5
    apples = apples_mesh(tree)
    assert len(apples.faces) == 80 * tree.n_apples
    assert np.allclose(apples.vertices.reshape(tree.n_apples, -1, 3).mean(axis=1), tree.apple_xyz)


def test_obstacles_mesh_concatenates_all_trees(tmp_path: Path) -> None:
    world = tile_orchard(
        "b",
        rows=2,
        trees_per_row=2,
        row_spacing_m=3.5,
        tree_spacing_m=1.0,
        form="fruiting-wall",
        seed=0,
        headland_m=3.0,
    )
    mesh = obstacles_mesh(world)
    assert len(mesh.faces) == sum(len(wood_mesh(t).faces) for t in world.trees)
    path = write_obstacles(world, tmp_path / "out" / "obstacles.ply")
    back = trimesh.load(path, process=False)
    assert len(back.faces) == len(mesh.faces)
    assert np.allclose(back.vertices, mesh.vertices, atol=1e-6)  # float32 in PLY
    with pytest.raises(InputError, match="'.stl'"):
        write_obstacles(world, tmp_path / "o.stl")


def test_loaded_mesh_is_part_of_the_wood() -> None:
    from orchard.world import Tree

    box = trimesh.creation.box((0.2, 0.2, 2.0))
    tree = Tree(
        "t0", (0, 0, 0), [[0.5, 0, 1]], [0.04], wood_vertices=box.vertices, wood_faces=box.faces
    )
    assert len(obstacles_mesh(single_tree_world("w", tree)).faces) == 12
