"""The ray-crossing inside test: the faces it keeps, and its answers against trimesh's."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from orchard.validate.crossings import Crossings, closed_and_consistent, is_inside, volume6


def _closed_by_sorting(faces: np.ndarray) -> bool:
    """The rule written with sorts: every undirected edge twice, no directed edge twice."""
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n = int(f.max()) + 1
    a, b = f.reshape(-1), np.roll(f, -1, axis=1).reshape(-1)
    undirected = np.sort(np.minimum(a, b) * n + np.maximum(a, b))
    starts = np.flatnonzero(np.r_[True, undirected[1:] != undirected[:-1], True])
    directed = np.sort(a * n + b)
    return bool(np.all(np.diff(starts) == 2) and np.all(directed[1:] != directed[:-1]))


def _variants() -> list[tuple[str, np.ndarray]]:
    sphere = np.asarray(trimesh.creation.icosphere(subdivisions=2).faces)
    box = np.asarray(trimesh.creation.box().faces)
    two = np.concatenate([sphere, box + sphere.max() + 1])
    flipped = sphere.copy()
    flipped[7] = flipped[7, ::-1]
    pinched = sphere.copy()
    pinched[3, 1] = pinched[3, 0]
    return [
        ("sphere", sphere),
        ("two shells", two),
        ("one face missing", sphere[1:]),
        ("one face twice", np.concatenate([sphere, sphere[:1]])),
        ("one face twice, once flipped", np.concatenate([sphere, sphere[:1, ::-1]])),
        ("one face flipped", flipped),
        ("a face with a repeated corner", pinched),
        ("a lone face", np.array([[0, 1, 2]])),
        ("a face and its flip", np.array([[0, 1, 2], [0, 2, 1]])),
    ]


@pytest.mark.parametrize(("name", "faces"), _variants())
def test_closed_agrees_with_the_sorting_rule(name: str, faces: np.ndarray) -> None:
    assert closed_and_consistent(faces) == _closed_by_sorting(faces), name


def test_the_volume_is_the_sum_of_the_terms() -> None:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    terms = (
        a[:, 0] * (b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1])
        + a[:, 1] * (b[:, 2] * c[:, 0] - b[:, 0] * c[:, 2])
        + a[:, 2] * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    )
    assert volume6(v, f) == float(terms.sum())
    assert volume6(v, f) == pytest.approx(6.0 * mesh.volume)
    assert volume6(v, f[:, ::-1]) < 0.0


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
