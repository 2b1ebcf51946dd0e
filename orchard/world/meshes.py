"""What trimesh loaded, as a list of triangle meshes."""

from __future__ import annotations

import trimesh


def triangle_meshes(loaded: object) -> list[trimesh.Trimesh]:
    """The triangle meshes of what ``trimesh.load`` returned (a scene's with transforms)."""
    if isinstance(loaded, trimesh.Scene):
        return [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
    if isinstance(loaded, trimesh.Trimesh):
        return [loaded]
    return []
