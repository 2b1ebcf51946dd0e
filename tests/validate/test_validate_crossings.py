"""The ray-crossing inside test: the faces it keeps, and its answers against trimesh's."""

from __future__ import annotations

import numpy as np
import trimesh

from orchard.validate.crossings import Crossings, closed_and_consistent, is_inside, volume6


def _mesh() -> trimesh.Trimesh:
    parts = [
        trimesh.creation.cylinder(radius=0.05, height=1.2, sections=10),
        trimesh.creation.box(extents=[0.3, 0.2, 0.1]),  # vertical side faces: seen edge-on
    ]
    parts[1].apply_translation([0.2, 0.0, 0.3])
    return trimesh.util.concatenate(parts)


def test_the_faces_kept_are_those_not_seen_edge_on() -> None:
    mesh = _mesh()
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    tri = v[f]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    keep = area2 != 0.0
    assert 0 < keep.sum() < len(f)
    got = Crossings(v, f)
    assert np.array_equal(got._a, a[keep]) and np.array_equal(got._c, c[keep])
    assert np.array_equal(got._sign, np.sign(area2[keep]).astype(np.int64))
    lo = np.minimum(np.minimum(a, b), c)[keep]
    hi = np.maximum(np.maximum(a, b), c)[keep]
    assert np.array_equal(got._box, np.vstack([lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1], hi[:, 2]]))


def test_inside_agrees_with_trimesh() -> None:
    rng = np.random.default_rng(2)
    mesh = trimesh.creation.cylinder(radius=0.05, height=1.2, sections=10)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    points = rng.uniform([-0.08, -0.08, -0.7], [0.08, 0.08, 0.7], (400, 3))
    cross = Crossings(v, f)
    closed, orientation = closed_and_consistent(f), float(np.sign(volume6(v, f)))
    got = [is_inside(*cross.crossings(p), closed, orientation) for p in points]
    want = mesh.contains(points)
    assert closed and 50 < want.sum() < 350
    assert got == list(want)
