"""Where the pictures get their wood: an obstacle mesh, or the world's trees one by one.

A :class:`Wood` answers two questions: the triangles of one tree (for its 3D
picture) and a mesh of all wood for the scene. :class:`MeshWood` answers them
from an obstacle mesh read from a plan folder (continuations), :class:`PieceWood` from
the per-tree pieces of a plan folder's obstacle file (``orchard show``);
:class:`WorldWood` from the planned world itself, tree by tree, so ``orchard
plan`` never builds the block's whole obstacle mesh for its pictures: a tree's
picture gets exactly that tree's wood (the same triangles the obstacle file
holds for it), and the scene gets display capsules (``DISPLAY_SECTORS`` sides,
cone caps: 24 faces instead of the obstacle file's 64, so scene.glb's wood is
about 2.6x smaller) plus any loaded wood meshes unchanged.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from orchard.obstacle_file import ObstacleLayout
from orchard.report.draw_data import PlanIndex
from orchard.world.export import capsule_mesh_arrays, wood_mesh
from orchard.world.tree import World

MAX_WOOD_FACES = 15000  # more faces are thinned evenly (the picture stays light)
NEAR_M = 3.0  # wood farther than this from the tree's base (in x/y) is never its own
DISPLAY_SECTORS = 6  # sides of a display capsule
DISPLAY_RINGS = 1  # rings per end: the caps are cones


class Wood(Protocol):
    """Wood for the pictures."""

    def tree_triangles(self, index: PlanIndex, tree: int) -> np.ndarray:
        """Triangles ``(m, 3, 3)`` of tree ``tree`` (an index into ``index.tree_ids``)."""
        ...

    def display_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """Vertices ``(v, 3)`` and faces ``(f, 3)`` of all wood, for the 3D scene."""
        ...


def thin(tri: np.ndarray, most: int = MAX_WOOD_FACES) -> np.ndarray:
    """At most ``most`` of the triangles ``tri``, taken evenly."""
    if len(tri) > most:
        return tri[np.linspace(0, len(tri) - 1, most).astype(np.int64)]
    return tri


class MeshWood:
    """Wood from one obstacle mesh: a tree's wood is the faces nearest (in x/y) its base."""

    def __init__(self, mesh: trimesh.Trimesh) -> None:
        self.mesh = mesh

    def tree_triangles(self, index: PlanIndex, tree: int) -> np.ndarray:
        verts = np.asarray(self.mesh.vertices, dtype=np.float64)
        faces = np.asarray(self.mesh.faces, dtype=np.int64)
        if len(faces) == 0:
            return np.zeros((0, 3, 3))
        base = index.tree_base[tree, :2]
        first = verts[faces[:, 0], :2]
        near = np.flatnonzero(np.abs(first - base).max(axis=1) < NEAR_M)
        tri = verts[faces[near]]
        if len(index.tree_ids) > 1 and len(tri):
            _, nearest = cKDTree(index.tree_base[:, :2]).query(tri.mean(axis=1)[:, :2])
            tri = tri[nearest == tree]
        return thin(tri)

    def display_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.mesh.vertices), np.asarray(self.mesh.faces)


class WorldWood:
    """Wood built from the world's trees, one tree at a time (see the module docstring)."""

    def __init__(self, world: World) -> None:
        self.world = world
        self._tree_of = {t.id: t for t in world.trees}

    def tree_triangles(self, index: PlanIndex, tree: int) -> np.ndarray:
        found = self._tree_of.get(index.tree_ids[tree])
        if found is None:
            return np.zeros((0, 3, 3))
        mesh = wood_mesh(found)
        return thin(np.asarray(mesh.vertices)[np.asarray(mesh.faces)])

    def display_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        trees = self.world.trees
        parts: list[tuple[np.ndarray, np.ndarray]] = []
        if trees:
            parts.append(
                capsule_mesh_arrays(
                    np.vstack([t.branch_p0 for t in trees]),
                    np.vstack([t.branch_p1 for t in trees]),
                    np.concatenate([t.branch_radius_m for t in trees]),
                    sectors=DISPLAY_SECTORS,
                    rings=DISPLAY_RINGS,
                )
            )
            parts += [(t.wood_vertices, t.wood_faces) for t in trees]
        verts, faces, offset = [], [], 0
        for v, f in parts:
            if len(f):
                verts.append(np.asarray(v, dtype=np.float64))
                faces.append(np.asarray(f, dtype=np.int64) + offset)
                offset += len(v)
        if not faces:
            return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
        return np.vstack(verts), np.vstack(faces)


class PieceWood:
    """Wood from an obstacle file with per-tree pieces (:mod:`orchard.obstacle_file`): a
    tree's wood is exactly its piece, read alone, so drawing one tree of a farm's plan
    reads that tree's triangles, not the whole file; the scene reads the whole file."""

    def __init__(self, layout: ObstacleLayout) -> None:
        self.layout = layout
        self._piece = {name: k for k, name in enumerate(layout.names)}

    def tree_triangles(self, index: PlanIndex, tree: int) -> np.ndarray:
        k = self._piece.get(index.tree_ids[tree])
        if k is None:
            return np.zeros((0, 3, 3))
        with self.layout.open() as handle:
            v, f = self.layout.read_piece(k, handle)
        return thin(v[f])

    def display_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        whole = self.layout.whole()
        with whole.open() as handle:
            return whole.read_piece(0, handle)


def as_wood(wood: Wood | trimesh.Trimesh) -> Wood:
    """``wood`` itself, or an obstacle mesh wrapped as :class:`MeshWood`."""
    return MeshWood(wood) if isinstance(wood, trimesh.Trimesh) else wood
