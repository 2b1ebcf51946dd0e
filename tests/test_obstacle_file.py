"""The obstacle PLY's per-tree pieces: the trees' wood, read by offset, exactly the whole file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from orchard.errors import InputError
from orchard.obstacle_file import read_layout
from orchard.world import Tree, World, obstacles_mesh, tile_orchard, write_obstacles
from orchard.world.export import read_obstacles, wood_arrays, wood_counts


def block() -> World:
    return tile_orchard(
        "b",
        rows=2,
        trees_per_row=3,
        row_spacing_m=3.5,
        tree_spacing_m=1.0,
        form="tall-spindle",
        seed=1,
        headland_m=3.0,
    )


def test_pieces_are_each_trees_wood_in_file_order(tmp_path: Path) -> None:
    world = block()
    path = write_obstacles(world, tmp_path / "obstacles.ply")
    layout = read_layout(path)
    assert layout is not None and layout.has_pieces
    assert layout.names == tuple(t.id for t in world.trees)
    with layout.open() as handle:
        for k, tree in enumerate(world.trees):
            verts, faces = layout.read_piece(k, handle)
            want_v, want_f = wood_arrays(tree)
            assert (len(verts), len(faces)) == wood_counts(tree)
            assert np.array_equal(verts, want_v.astype(np.float32).astype(np.float64))
            assert np.array_equal(faces, want_f)


def test_the_whole_file_is_the_worlds_mesh_for_any_ply_reader(tmp_path: Path) -> None:
    world = block()
    path = write_obstacles(world, tmp_path / "obstacles.ply")
    mesh = obstacles_mesh(world)
    back = trimesh.load(path, process=False)
    assert np.array_equal(back.faces, mesh.faces)
    assert np.array_equal(back.vertices, mesh.vertices.astype(np.float32).astype(np.float64))
    ours = read_obstacles(path)
    assert np.array_equal(ours.vertices, back.vertices) and np.array_equal(ours.faces, back.faces)
    again = write_obstacles(world, tmp_path / "again.ply")
    assert again.read_bytes() == path.read_bytes()  # same world, same bytes
    # trimesh writes the same data, without the piece lines
    plain = back.export(file_type="ply", encoding="binary")
    raw = path.read_bytes()
    assert plain[plain.index(b"end_header\n") :] == raw[raw.index(b"end_header\n") :]


def test_a_ply_without_pieces_is_one_piece_and_other_files_have_no_layout(tmp_path: Path) -> None:
    mesh = trimesh.creation.box()
    plain = tmp_path / "plain.ply"
    plain.write_bytes(mesh.export(file_type="ply", encoding="binary"))
    layout = read_layout(plain)
    assert layout is not None and not layout.has_pieces and layout.n_pieces == 1
    with layout.open() as handle:
        verts, faces = layout.read_piece(0, handle)
    assert np.array_equal(faces, mesh.faces) and np.allclose(verts, mesh.vertices)
    ascii_ply = tmp_path / "ascii.ply"
    ascii_ply.write_bytes(mesh.export(file_type="ply", encoding="ascii"))
    glb = write_obstacles(block(), tmp_path / "obstacles.glb")
    assert read_layout(ascii_ply) is None and read_layout(glb) is None
    assert len(read_obstacles(glb).faces) == len(obstacles_mesh(block()).faces)


def test_trees_without_wood_are_empty_pieces(tmp_path: Path) -> None:
    bare = Tree("bare", (5.0, 0.0, 0.0), [[5.0, 0.3, 1.0]], [0.04])
    world = block()
    world = World("w", (*world.trees, bare), (), 3.5, 1.0, 3.0)
    path = write_obstacles(world, tmp_path / "o.ply")
    layout = read_layout(path)
    assert layout is not None and layout.names[-1] == "bare"
    with layout.open() as handle:
        verts, faces = layout.read_piece(layout.n_pieces - 1, handle)
    assert len(verts) == len(faces) == 0
    assert len(trimesh.load(path, process=False).faces) == len(obstacles_mesh(world).faces)


def test_a_loaded_mesh_follows_its_trees_capsules(tmp_path: Path) -> None:
    box = trimesh.creation.box((0.2, 0.2, 2.0))
    tree = Tree(
        "t0",
        (0, 0, 0),
        [[0.5, 0, 1]],
        [0.04],
        [[0, 0, 0]],
        [[0, 0, 1]],
        [0.05],
        wood_vertices=box.vertices,
        wood_faces=box.faces,
    )
    path = write_obstacles(World("w", (tree,), (), 3.5, 1.0, 3.0), tmp_path / "o.ply")
    layout = read_layout(path)
    assert layout is not None
    with layout.open() as handle:
        verts, faces = layout.read_piece(0, handle)
    assert len(faces) == wood_counts(tree)[1] == 64 + 12
    assert np.array_equal(faces[-12:], np.asarray(box.faces) + len(verts) - 8)


def _edit_header(path: Path, old: bytes, new: bytes) -> None:
    raw = path.read_bytes()
    end = raw.index(b"end_header\n")
    path.write_bytes(raw[:end].replace(old, new, 1) + raw[end:])


def test_broken_pieces_are_one_line_errors(tmp_path: Path) -> None:
    world = block()
    first, second = world.trees[0].id, world.trees[1].id
    nv0, nf0 = wood_counts(world.trees[0])
    nv1, nf1 = wood_counts(world.trees[1])

    def fresh(name: str) -> Path:
        return write_obstacles(world, tmp_path / name)

    short = fresh("short.ply")
    line = f'piece {nv0} {nf0} "{first}"'
    _edit_header(short, line.encode(), f'piece {nv0} 1 "{first}"'.encode())
    with pytest.raises(InputError, match="pieces hold"):
        read_layout(short)
    cut = fresh("cut.ply")
    cut.write_bytes(cut.read_bytes()[:-13])
    with pytest.raises(InputError, match="truncated"):
        read_layout(cut)
    # the first piece claims a vertex of the second: its faces leave it
    moved = fresh("moved.ply")
    _edit_header(
        moved,
        f'piece {nv0} {nf0} "{first}"\ncomment piece {nv1} {nf1} "{second}"'.encode(),
        f'piece {nv0 - 1} {nf0} "{first}"\ncomment piece {nv1 + 1} {nf1} "{second}"'.encode(),
    )
    layout = read_layout(moved)
    assert layout is not None
    with layout.open() as handle, pytest.raises(InputError, match=f"'{first}'.*outside it"):
        layout.read_faces(0, handle)
    junk = fresh("junk.ply")
    _edit_header(junk, f'"{first}"'.encode(), b"not json")
    with pytest.raises(InputError, match="bad piece line"):
        read_layout(junk)


def test_far_from_the_origin_the_vertices_are_written_in_double_precision(tmp_path: Path) -> None:
    """A digitised block in map coordinates lies kilometres from the origin, where
    float32 moves a vertex by centimetres: such a file is written in double precision
    and reads back exactly; a world near the origin stays float32."""
    near = write_obstacles(block(), tmp_path / "near.ply")
    assert read_layout(near).vertex_dtype == np.float32  # type: ignore[union-attr]
    world = tile_orchard(
        "far", rows=1, trees_per_row=2, row_spacing_m=3.5, tree_spacing_m=1.0,
        form="tall-spindle", seed=1, headland_m=3.0, origin=(512_345.6, 5_412_345.6),
    )  # fmt: skip
    path = write_obstacles(world, tmp_path / "far.ply")
    layout = read_layout(path)
    assert layout is not None and layout.vertex_dtype == np.float64
    with layout.open() as handle:
        for k, tree in enumerate(world.trees):
            verts, faces = layout.read_piece(k, handle)
            want_v, want_f = wood_arrays(tree)
            assert np.array_equal(verts, want_v) and np.array_equal(faces, want_f)
    back = trimesh.load(path, process=False)  # any PLY reader reads the same
    assert np.array_equal(back.vertices, obstacles_mesh(world).vertices)
    # float32 would have moved the vertices by up to a quarter of a metre ulp
    err = np.abs(back.vertices.astype(np.float32).astype(np.float64) - back.vertices).max()
    assert err > 1e-3
