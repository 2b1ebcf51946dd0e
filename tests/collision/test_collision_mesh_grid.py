"""The triangle grid's compiled filing agrees, array for array, with a plain numpy one."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from orchard.collision.mesh_kernels import (
    BORDER_M,
    MAX_CELLS,
    MIN_CELL_M,
    triangle_grid,
)


def _reference(tri: np.ndarray, grow_m: float) -> dict[str, np.ndarray | float]:
    """The grid of ``tri`` by numpy: boxes grown by ``grow_m``, cells of that size."""
    pad = grow_m + BORDER_M
    v0, v1, v2 = tri[:, 0], tri[:, 1], tri[:, 2]
    lo = np.minimum(np.minimum(v0, v1), v2) - pad
    hi = np.maximum(np.maximum(v0, v1), v2) + pad
    origin, top = lo.min(axis=0), hi.max(axis=0)
    h = max(MIN_CELL_M, pad)
    while np.prod(np.floor((top - origin) / h) + 1) > MAX_CELLS:
        h *= 1.25
    shape = (np.floor((top - origin) / h) + 1).astype(np.int64)
    i0 = np.floor((lo - origin) / h).astype(np.int64)
    i1 = np.minimum(np.floor((hi - origin) / h).astype(np.int64), shape - 1)
    cells: list[list[int]] = [[] for _ in range(int(np.prod(shape)))]
    for t in range(len(tri)):
        for x in range(i0[t, 0], i1[t, 0] + 1):
            for y in range(i0[t, 1], i1[t, 1] + 1):
                for z in range(i0[t, 2], i1[t, 2] + 1):
                    cells[(x * shape[1] + y) * shape[2] + z].append(t)
    centre = (v0 + v1 + v2) / 3.0
    d2 = [((v - centre) ** 2).sum(axis=1) for v in (v0, v1, v2)]
    return {
        "origin": origin,
        "cell_m": h,
        "shape": shape,
        "start": np.r_[0, np.cumsum([len(c) for c in cells])],
        "items": np.array([t for c in cells for t in c], dtype=np.int64),
        "centre": centre,
        "radius": np.sqrt(np.maximum(np.maximum(d2[0], d2[1]), d2[2])),
    }


@pytest.mark.parametrize("grow_m", [0.0, 0.045, 0.3])
def test_the_grid_is_the_plain_one(grow_m: float) -> None:
    rng = np.random.default_rng(4)
    mesh = trimesh.creation.cylinder(radius=0.04, height=1.3, sections=12)
    mesh.apply_translation([0.3, -0.2, 0.9])
    soup = rng.uniform(-1.0, 1.0, (200, 1, 3)) + rng.normal(scale=0.05, size=(200, 3, 3))
    tri = np.concatenate([np.asarray(mesh.vertices)[np.asarray(mesh.faces)], soup])
    tri[-1] = tri[-1, 0]  # a triangle collapsed to a point
    grid = triangle_grid(tri, grow_m)
    want = _reference(tri, grow_m)
    for name, value in want.items():
        got = getattr(grid, name)
        assert np.array_equal(np.asarray(got), np.asarray(value)), name
    assert np.array_equal(grid.tri, tri)


def test_an_empty_grid() -> None:
    grid = triangle_grid(np.zeros((0, 3, 3)), 0.1)
    assert len(grid.items) == 0 and grid.start[-1] == 0
