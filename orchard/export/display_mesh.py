"""The wood for display: the plan's obstacle mesh, simplified when it is large.

Simplification is vertex clustering: vertices are snapped to a grid of
``cell_m`` cubes, merged, and triangles that collapse are dropped; the cell
grows until at most ``max_faces`` triangles remain. Deterministic, numpy only, and
good enough to look at (never used for any check).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from orchard.plan_reader import read_plan, read_plan_obstacles

MAX_FACES = 400_000
FIRST_CELL_M = 0.01


@dataclass(frozen=True)
class DisplayMesh:
    vertices: np.ndarray  # (n, 3) float64
    faces: np.ndarray  # (m, 3) int64
    simplified: bool


def cluster(vertices: np.ndarray, faces: np.ndarray, cell_m: float) -> DisplayMesh:
    """One round of vertex clustering on a grid of ``cell_m``."""
    keys = np.floor(vertices / cell_m).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    sums = np.zeros((len(first), 3))
    np.add.at(sums, inverse, vertices)
    counts = np.bincount(inverse, minlength=len(first)).astype(np.float64)
    merged = sums / counts[:, None]
    f = inverse[faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    _, first_copy = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    return DisplayMesh(merged, f[np.sort(first_copy)].astype(np.int64), True)


def simplify(vertices: np.ndarray, faces: np.ndarray, max_faces: int = MAX_FACES) -> DisplayMesh:
    """The mesh itself when small enough, else clustered on ever coarser grids."""
    if len(faces) <= max_faces:
        return DisplayMesh(vertices, faces, False)
    cell = FIRST_CELL_M
    mesh = cluster(vertices, faces, cell)
    while len(mesh.faces) > max_faces:
        cell *= 1.5
        mesh = cluster(vertices, faces, cell)
    return mesh


def read_display_mesh(plan_dir: str | Path, max_faces: int = MAX_FACES) -> DisplayMesh:
    """The plan folder's obstacle mesh for display."""
    plan = read_plan(plan_dir)
    mesh = read_plan_obstacles(plan_dir, plan)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    return simplify(vertices, faces, max_faces)
