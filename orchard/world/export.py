"""Triangle meshes of trees and worlds (for collision checks, viewers and plan files).

Capsules become closed low-poly capsule meshes INSCRIBED in the true capsule: every
vertex lies on the capsule's surface (``SECTORS`` vertices around each of ``RINGS``
latitude rings per hemisphere, the last ring on the equator, and the two poles), so
the mesh, the convex hull of those vertices, lies inside the convex capsule. The
planner checks the true capsules, so whatever it found clear of them by a margin is
clear of the exported mesh by at least that margin: the validator's sweeps against
the obstacle file need no tessellation tolerance (docs/validation.md). Between vertices the
mesh falls short of the capsule's surface by up to ``1 - cos(pi / SECTORS)`` of its
radius along the cylinder and ``1 - cos(pi / SECTORS) cos(pi / (4 RINGS))`` in the end
caps (7.6 % and 14.6 % for 8 sectors and 2 rings). Each capsule stays its own closed shell:
shells of touching capsules overlap (no boolean union), so ray-parity inside tests on
the combined mesh are unreliable where shells overlap; test the primitives or each
shell instead.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from orchard.errors import InputError
from orchard.obstacle_file import read_layout, vertex_kind, write_pieces
from orchard.world.tree import Tree, World

SECTORS = 8  # polygon sides around the capsule axis
RINGS = 2  # latitude rings per hemisphere; faces per capsule = 4 * RINGS * SECTORS


def _capsule_template(sectors: int, rings: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit capsule template: local vertices (all on the unit capsule's surface), +1/-1
    end flag per vertex, faces."""
    delta = np.pi / (2 * rings)
    theta = (np.arange(rings) + 1.0) * delta  # polar angles of the upper rings, to the equator
    rho = np.sin(theta)
    z = np.cos(theta)
    rho = np.concatenate([rho, rho[::-1]])
    z = np.concatenate([z, -z[::-1]])
    side = np.concatenate([np.ones(rings), -np.ones(rings)])
    phi = 2 * np.pi * np.arange(sectors) / sectors
    ring_xyz = np.stack(
        [
            np.outer(rho, np.cos(phi)),
            np.outer(rho, np.sin(phi)),
            np.repeat(z[:, None], sectors, axis=1),
        ],
        axis=-1,
    ).reshape(-1, 3)
    verts = np.vstack([[0.0, 0.0, 1.0], ring_xyz, [0.0, 0.0, -1.0]])
    ends = np.concatenate([[1.0], np.repeat(side, sectors), [-1.0]])
    last = len(verts) - 1
    j = np.arange(sectors)
    jn = (j + 1) % sectors
    faces = [np.column_stack([np.zeros(sectors, int), 1 + j, 1 + jn])]
    for k in range(2 * rings - 1):
        a, b = 1 + k * sectors, 1 + (k + 1) * sectors
        faces.append(np.column_stack([a + j, b + j, b + jn]))
        faces.append(np.column_stack([a + j, b + jn, a + jn]))
    lo = 1 + (2 * rings - 1) * sectors
    faces.append(np.column_stack([np.full(sectors, last), lo + jn, lo + j]))
    return verts, ends, np.vstack(faces).astype(np.int64)


def capsule_mesh_arrays(
    p0: np.ndarray, p1: np.ndarray, radius: np.ndarray, sectors: int = SECTORS, rings: int = RINGS
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of inscribed meshes of many capsules (one closed shell each)."""
    p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 3)
    p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 3)
    radius = np.asarray(radius, dtype=np.float64).reshape(-1)
    tv, tends, tf = _capsule_template(sectors, rings)
    if len(p0) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    axis = p1 - p0
    half = np.linalg.norm(axis, axis=1) / 2.0
    u = np.where(half[:, None] > 0, axis / np.where(half > 0, 2 * half, 1.0)[:, None], [0, 0, 1.0])
    helper = np.where(np.abs(u[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(u, e1)
    frame = np.stack([e1, e2, u], axis=1)  # (m, 3 local axes, 3 world)
    local = np.einsum("vk,mkw->mvw", tv, frame) * radius[:, None, None]
    shift = (tends[None, :, None] * half[:, None, None]) * u[:, None, :]
    verts = ((p0 + p1) / 2.0)[:, None, :] + local + shift
    faces = tf[None, :, :] + (np.arange(len(p0)) * len(tv))[:, None, None]
    return verts.reshape(-1, 3), faces.reshape(-1, 3)


def _mesh(parts: list[tuple[np.ndarray, np.ndarray]]) -> trimesh.Trimesh:
    verts, faces = _concat(parts)
    return trimesh.Trimesh(verts, faces, process=False)


def _wood_parts(tree: Tree) -> list[tuple[np.ndarray, np.ndarray]]:
    capsules = capsule_mesh_arrays(tree.branch_p0, tree.branch_p1, tree.branch_radius_m)
    return [capsules, (tree.wood_vertices, tree.wood_faces)]


def wood_mesh(tree: Tree) -> trimesh.Trimesh:
    """All wood of one tree: inscribed capsule meshes plus its loaded mesh."""
    return _mesh(_wood_parts(tree))


def apples_mesh(tree: Tree, subdivisions: int = 1) -> trimesh.Trimesh:
    """Apples as icospheres (80 faces each by default), for pictures only."""
    ico = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.asarray(ico.vertices)[None, :, :] * tree.apple_radius_m[:, None, None]
    v = v + tree.apple_xyz[:, None, :]
    f = (
        np.asarray(ico.faces)[None, :, :]
        + (np.arange(tree.n_apples) * len(ico.vertices))[:, None, None]
    )
    return _mesh([(v.reshape(-1, 3), f.reshape(-1, 3))])


def wood_arrays(tree: Tree) -> tuple[np.ndarray, np.ndarray]:
    """All wood of one tree as arrays ``(vertices (n, 3), faces (m, 3))``: its inscribed
    capsule meshes, then its loaded mesh (the order of :func:`wood_mesh`)."""
    return _concat(_wood_parts(tree))


def wood_counts(tree: Tree) -> tuple[int, int]:
    """``(vertices, faces)`` of :func:`wood_arrays` without building them."""
    tv, _, tf = _capsule_template(SECTORS, RINGS)
    n = len(tree.branch_p0)
    nv, nf = n * len(tv), n * len(tf)
    if len(tree.wood_faces):  # a part without faces adds nothing (see _concat)
        nv, nf = nv + len(tree.wood_vertices), nf + len(tree.wood_faces)
    return nv, nf


def _concat(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    verts, faces, offset = [], [], 0
    for v, f in parts:
        if len(f) == 0:
            continue
        verts.append(v)
        faces.append(f + offset)
        offset += len(v)
    if not faces:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.vstack(verts), np.vstack(faces)


def obstacles_mesh(world: World) -> trimesh.Trimesh:
    """All wood of all trees of a world as one mesh, tree after tree (each tree's
    vertices and faces one run, as in the obstacle file's pieces)."""
    return _mesh([wood_arrays(t) for t in world.trees])


def write_obstacles(world: World, path: str | Path) -> Path:
    """Write the world's wood as binary PLY with one piece per tree
    (:mod:`orchard.obstacle_file`; one tree in memory at a time), or as GLB (one
    mesh, no pieces) when ``path`` ends in .glb. The triangles are those of
    :func:`obstacles_mesh`, in its order; PLY vertices in float32 near the origin and
    in double precision where float32 would move them (``obstacle_file.vertex_kind``),
    GLB vertices always in float32 (glTF has no other)."""
    path = Path(path)
    kind = path.suffix.lower().lstrip(".")
    if kind not in ("ply", "glb"):
        raise InputError(f"obstacle files are .ply or .glb, got {path.suffix!r}", path)
    trees = world.trees
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if kind == "ply":
            counts = [wood_counts(t) for t in trees]
            far = max((float(np.abs(t.bounds()).max()) for t in trees), default=0.0)
            write_pieces(
                path,
                [t.id for t in trees],
                counts,
                lambda k: wood_arrays(trees[k]),
                kind=vertex_kind(far),
            )
        else:
            data = obstacles_mesh(world).export(file_type="glb")
            assert isinstance(data, bytes)
            path.write_bytes(data)
    except OSError as exc:
        raise InputError(f"cannot write obstacle mesh: {exc.strerror}", path) from None
    return path


def read_obstacles(path: str | Path) -> trimesh.Trimesh:
    """Read a whole obstacle mesh written by :func:`write_obstacles` (any format trimesh
    reads; orchard's binary PLY directly, the same values trimesh would give)."""
    path = Path(path)
    layout = read_layout(path)
    if layout is not None:
        with layout.open() as handle:
            verts, faces = layout.whole().read_piece(0, handle)
        return trimesh.Trimesh(verts, faces, process=False)
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds
        raise InputError(f"cannot read obstacle mesh: {exc}", path) from None
    if not isinstance(mesh, trimesh.Trimesh):
        raise InputError("obstacle file holds no triangle mesh", path)
    return mesh
