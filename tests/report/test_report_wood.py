"""The pictures' wood from the world tree by tree: the obstacle file's triangles, tree for
tree, and a lighter scene mesh of the same branches."""

from __future__ import annotations

import numpy as np
import trimesh

from orchard.report.draw_data import index_plan
from orchard.report.scene import build_scene
from orchard.report.wood import DISPLAY_SECTORS, MeshWood, WorldWood, thin
from orchard.world import load_world, obstacles_mesh
from orchard.world.export import wood_mesh


def _rows(tri: np.ndarray) -> set[tuple[float, ...]]:
    return {tuple(np.round(t.reshape(-1), 9)) for t in tri}


def test_world_wood_of_a_tree_is_that_trees_triangles_of_the_obstacle_file(demo):
    plan, mesh = demo
    world = load_world("demo")
    index = index_plan(plan)
    wood = WorldWood(world)
    whole = _rows(np.asarray(mesh.vertices)[np.asarray(mesh.faces)])
    total = 0
    for t, tree in enumerate(world.trees):
        tri = wood.tree_triangles(index, index.tree_ids.index(tree.id))
        own = wood_mesh(tree)
        assert len(tri) == len(own.faces) > 0
        assert _rows(tri) <= whole
        total += len(tri)
        assert t == index.tree_ids.index(tree.id)
    assert total == len(mesh.faces)


def test_display_mesh_has_every_branch_in_fewer_faces(demo):
    _, mesh = demo
    world = load_world("demo")
    verts, faces = WorldWood(world).display_mesh()
    branches = sum(len(t.branch_radius_m) for t in world.trees)
    assert len(faces) == branches * 4 * DISPLAY_SECTORS
    assert len(faces) < len(mesh.faces) / 2
    lo, hi = np.asarray(mesh.bounds)
    # display capsules are inscribed too: inside the obstacle mesh's box, nearly filling it
    assert (verts.min(axis=0) >= lo - 1e-9).all() and (verts.max(axis=0) <= hi + 1e-9).all()
    assert np.allclose(verts.min(axis=0), lo, atol=0.03)
    assert np.allclose(verts.max(axis=0), hi, atol=0.03)
    assert verts[faces].shape == (len(faces), 3, 3)


def test_scene_from_world_wood_is_smaller_than_from_the_mesh(demo):
    plan, mesh = demo
    world = load_world("demo")
    heavy = build_scene(plan, mesh).export(file_type="glb")
    light = build_scene(plan, WorldWood(world)).export(file_type="glb")
    assert isinstance(heavy, bytes) and isinstance(light, bytes)
    wood_heavy = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    wood_bytes = len(trimesh.Scene(wood_heavy).export(file_type="glb"))
    assert len(heavy) - len(light) > 0.55 * wood_bytes  # the wood's share shrinks > 2.2x
    scene = trimesh.load(trimesh.util.wrap_as_stream(light), file_type="glb")
    assert "wood" in scene.geometry and len(scene.geometry["wood"].faces) > 0


def test_mesh_wood_keeps_the_obstacle_mesh_for_the_scene(demo):
    _, mesh = demo
    verts, faces = MeshWood(mesh).display_mesh()
    assert len(faces) == len(mesh.faces) and len(verts) == len(mesh.vertices)
    assert len(obstacles_mesh(load_world("demo")).faces) == len(faces)


def test_thin_keeps_the_first_and_last_and_at_most_the_limit():
    tri = np.arange(10 * 9, dtype=float).reshape(10, 3, 3)
    out = thin(tri, 4)
    assert len(out) == 4 and (out[0] == tri[0]).all() and (out[-1] == tri[-1]).all()
    assert thin(tri, 20) is tri


def test_piece_wood_of_a_tree_is_its_piece_of_the_plan_folders_file(demo, tmp_path):
    # orchard show draws a tree from its own piece of obstacles.ply: the same triangles
    # as the world's wood of that tree (float32 in the file), the whole file for the scene
    from orchard.obstacle_file import read_layout
    from orchard.report.wood import PieceWood
    from orchard.world import write_obstacles

    plan, mesh = demo
    world = load_world("demo")
    path = write_obstacles(world, tmp_path / "obstacles.ply")
    layout = read_layout(path)
    assert layout is not None and layout.has_pieces
    index = index_plan(plan)
    pieces, whole = PieceWood(layout), WorldWood(world)
    for tree in world.trees:
        t = index.tree_ids.index(tree.id)
        got, want = pieces.tree_triangles(index, t), whole.tree_triangles(index, t)
        assert got.shape == want.shape and np.allclose(got, want, atol=1e-5)
    verts, faces = pieces.display_mesh()
    assert len(faces) == len(mesh.faces)
