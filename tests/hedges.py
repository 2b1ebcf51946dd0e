"""A hedge's wood for the tests: a trellis along y = 0, as a mesh."""

from __future__ import annotations

import numpy as np
import trimesh


def trellis(length_m: float) -> trimesh.Trimesh:
    """Posts (8 cm square, 3 m tall) every metre from x = 0 to ``length_m`` and two
    wires (1 cm square) at 1 m and 2 m."""
    parts = []
    for x in np.arange(0.0, length_m + 1e-9, 1.0):
        post = trimesh.creation.box([0.08, 0.08, 3.0])
        post.apply_translation([x, 0.0, 1.5])
        parts.append(post)
    for z in (1.0, 2.0):
        wire = trimesh.creation.box([length_m, 0.01, 0.01])
        wire.apply_translation([length_m / 2, 0.0, z])
        parts.append(wire)
    return trimesh.util.concatenate(parts)
