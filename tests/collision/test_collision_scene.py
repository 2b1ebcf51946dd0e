"""FclScene: agreement with the exact numpy checker, mesh surfaces and mesh insides."""

import numpy as np
import pytest
import trimesh

from orchard.collision import CapsuleChecker, FclScene, MeshInside, segment_segment_distance
from orchard.collision.scene import _placements
from orchard.errors import InputError

NO_CAPS = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))


def _random_capsules(rng: np.random.Generator, b: int) -> tuple[np.ndarray, ...]:
    p0 = rng.uniform(-1, 1, (b, 3))
    p1 = p0 + rng.normal(0, 0.3, (b, 3))
    return p0, p1, rng.uniform(0.01, 0.05, b)


def test_fcl_agrees_with_numpy_on_random_segments() -> None:
    rng = np.random.default_rng(11)
    p0, p1, r = _random_capsules(rng, 200)
    radius = 0.08
    scene = FclScene(p0, p1, r, sphere_radius_m=radius)
    ref = CapsuleChecker(p0, p1, r, radius)
    n = 3000
    a = rng.uniform(-1.5, 1.5, (n, 3))
    b = a + rng.normal(0, 0.3, (n, 3))
    b[:300] = a[:300]  # zero-length sweeps are spheres
    fcl_free = np.array([scene.segment_free(a[i], b[i]) for i in range(n)])
    np_free = ref.segments_free(a, b)
    margin = (segment_segment_distance(a[:, None], b[:, None], p0, p1) - r).min(axis=1) - radius
    assert 0.2 < np_free.mean() < 0.9  # both outcomes well represented
    assert np.all(np.abs(margin[fcl_free != np_free]) < 1e-6)
    pts = np.array([scene.point_free(x) for x in a[:500]])
    assert np.array_equal(pts, np.array([ref.point_free(x) for x in a[:500]]))
    assert scene.n_segment_checks == n and scene.n_point_checks == 500


def test_fcl_near_contact_resolution() -> None:
    scene = FclScene([[0, 0, 0]], [[0, 0, 1]], [0.05], sphere_radius_m=0.1)
    for gap in (1e-4, 1e-5):
        assert scene.segment_free(np.array([0.15 + gap, -1, 0.5]), np.array([0.15 + gap, 1, 0.5]))
        assert not scene.segment_free(
            np.array([0.15 - gap, -1, 0.5]), np.array([0.15 - gap, 1, 0.5])
        )


def test_segment_free_radius_is_the_arm_check() -> None:
    scene = FclScene([[0, 0, 0]], [[0, 0, 1]], [0.05], sphere_radius_m=0.3)
    a, b = np.array([0.2, -1, 0.5]), np.array([0.2, 1, 0.5])
    assert not scene.segment_free(a, b)
    assert scene.segment_free_radius(a, b, 0.1)
    assert not scene.segment_free_radius(a, b, 0.2)


def test_batched_sweeps_equal_one_by_one_through_the_broadphase() -> None:
    """``segments_free_radius`` (FCL's narrow phase on the capsules near each sweep only)
    answers as the whole scene asked sweep by sweep, also within a hair of touching."""
    rng = np.random.default_rng(5)
    p0, p1, r = _random_capsules(rng, 150)
    scene = FclScene(p0, p1, r, sphere_radius_m=0.1)
    n = 2000
    a = rng.uniform(-1.5, 1.5, (n, 3))
    b = a + rng.normal(0, 0.3, (n, 3))
    b[:100] = a[:100]
    # sweeps parallel to a capsule's axis at 1e-5 m inside or outside touching
    k = rng.integers(0, len(p0), 200)
    axis = (p1[k] - p0[k]) / np.linalg.norm(p1[k] - p0[k], axis=1)[:, None]
    side = np.cross(axis, rng.normal(size=(200, 3)))
    side /= np.linalg.norm(side, axis=1)[:, None]
    off = (r[k] + 0.04 + np.where(np.arange(200) % 2 == 0, 1e-5, -1e-5))[:, None] * side
    a[-200:], b[-200:] = p0[k] + 0.25 * (p1[k] - p0[k]) + off, p0[k] + 0.75 * (p1[k] - p0[k]) + off
    one_by_one = np.array([scene.segment_free_radius(a[i], b[i], 0.04) for i in range(n)])
    batched = scene.segments_free_radius(a, b, 0.04)
    assert np.array_equal(batched, one_by_one)
    assert 0.2 < batched.mean() < 0.9
    assert scene.n_segment_checks == 2 * n
    assert not batched[-199::2].any()  # 1e-5 m into their capsule
    assert batched[-200::2].mean() > 0.3  # 1e-5 m clear of it (some meet other capsules)
    with pytest.raises(InputError, match=r"finite, got .* -> \[nan, nan, nan\]"):
        scene.segments_free_radius(a[:2], np.full((2, 3), np.nan), 0.04)
    assert scene.segments_free_radius(a[:0], b[:0], 0.04).shape == (0,)


def test_closed_mesh_inside_is_wood() -> None:
    mesh = trimesh.creation.capsule(height=1.0, radius=0.1, count=[16, 16])  # z from -0.6 to 0.6
    scene = FclScene(*NO_CAPS, mesh.vertices, mesh.faces, sphere_radius_m=0.02)
    assert scene.mesh_inside_test
    assert not scene.point_free(np.array([0.0, 0.0, 0.0]))  # deep inside: no surface contact
    assert not scene.segment_free(np.array([0, 0, -0.2]), np.array([0, 0, 0.2]))
    assert not scene.point_free(np.array([0.1, 0.0, 0.0]))  # on the surface
    assert scene.point_free(np.array([0.2, 0.0, 0.0]))
    assert not scene.segment_free(np.array([-0.5, 0, 0]), np.array([0.5, 0, 0]))
    assert scene.segment_free(np.array([-0.5, 0.2, 0]), np.array([0.5, 0.2, 0]))
    surface_only = FclScene(
        *NO_CAPS, mesh.vertices, mesh.faces, sphere_radius_m=0.02, mesh_inside_test=False
    )
    assert surface_only.point_free(np.array([0.0, 0.0, 0.0]))  # what a bare BVH reports


def test_mesh_scene_agrees_with_capsules_up_to_tessellation() -> None:
    rng = np.random.default_rng(5)
    p0, p1, r = _random_capsules(rng, 20)
    parts = []
    for i in range(len(p0)):
        d = p1[i] - p0[i]
        m = trimesh.creation.capsule(height=np.linalg.norm(d), radius=r[i], count=[24, 24])
        m.apply_transform(trimesh.geometry.align_vectors([0, 0, 1], d))
        m.apply_translation(0.5 * (p0[i] + p1[i]))
        parts.append(m)
    mesh = trimesh.util.concatenate(parts)
    radius = 0.05
    scene = FclScene(*NO_CAPS, mesh.vertices, mesh.faces, sphere_radius_m=radius)
    ref = CapsuleChecker(p0, p1, r, radius)
    n = 600
    a = rng.uniform(-1.2, 1.2, (n, 3))
    b = a + rng.normal(0, 0.3, (n, 3))
    mesh_free = np.array([scene.segment_free(a[i], b[i]) for i in range(n)])
    np_free = ref.segments_free(a, b)
    margin = (segment_segment_distance(a[:, None], b[:, None], p0, p1) - r).min(axis=1) - radius
    tess = float(r.max()) * (1 - np.cos(np.pi / 24)) + 1e-6  # how far the polygon cuts in
    assert np.all(np.abs(margin[mesh_free != np_free]) < tess)
    assert np.all(~mesh_free[margin < -tess])  # deeper hits are always seen
    # centres of the capsules are inside the (overlapping) closed parts
    mids = 0.5 * (p0 + p1)
    assert not any(scene.point_free(m) for m in mids)


def test_mesh_inside_handles_overlapping_closed_parts() -> None:
    a = trimesh.creation.box(extents=[1, 1, 1])
    b = trimesh.creation.box(extents=[1, 1, 1])
    b.apply_translation([0.5, 0.3, 0.2])
    mesh = trimesh.util.concatenate([a, b])
    inside = MeshInside(mesh.vertices, mesh.faces)
    assert inside.watertight and inside.winding_consistent
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.8, 1.3, (2000, 3))
    truth = np.all(np.abs(pts) < 0.5, axis=1) | np.all(np.abs(pts - [0.5, 0.3, 0.2]) < 0.5, axis=1)
    assert np.array_equal(np.array([inside.contains(p) for p in pts]), truth)
    # a point in the overlap: parity alone would call it outside
    assert inside.contains(np.array([0.25, 0.15, 0.1]))


def test_scene_rejects_bad_input() -> None:
    with pytest.raises(InputError, match="together"):
        FclScene(*NO_CAPS, mesh_vertices=np.zeros((3, 3)), sphere_radius_m=0.1)
    with pytest.raises(InputError, match="0..2, got 0..5"):
        FclScene(*NO_CAPS, np.zeros((3, 3)), np.array([[0, 1, 5]]), sphere_radius_m=0.1)
    with pytest.raises(InputError, match="-1"):
        FclScene(*NO_CAPS, sphere_radius_m=-1.0)
    empty = FclScene(*NO_CAPS, sphere_radius_m=0.1)
    assert empty.point_free(np.zeros(3)) and empty.segment_free(np.zeros(3), np.ones(3))


def test_open_and_misoriented_meshes() -> None:
    box = trimesh.creation.box(extents=[1, 1, 1])
    open_faces = box.faces[1:]
    assert MeshInside(box.vertices, open_faces).watertight is False
    scene = FclScene(*NO_CAPS, box.vertices, open_faces, sphere_radius_m=0.05)
    assert not scene.mesh_inside_test  # an open surface has no inside: surface checks only
    assert scene.point_free(np.zeros(3))
    flipped = box.faces.copy()
    flipped[0] = flipped[0, ::-1]
    inside = MeshInside(box.vertices, flipped)
    assert inside.watertight and not inside.winding_consistent
    assert inside.contains(np.array([0.1, 0.2, 0.05]))  # parity still works for one closed part
    assert not inside.contains(np.array([0.1, 0.2, 0.7]))


def test_capsule_placements_turn_z_onto_each_axis_as_one_capsule_alone() -> None:
    """All capsules are placed at once; each gets the rotation it would get alone (sums
    of squares left to right, as one row's dot product), bit for bit, and the
    rotation turns +z onto the axis (or its reverse)."""
    rng = np.random.default_rng(3)
    p0 = rng.normal(size=(300, 3))
    p1 = p0 + rng.normal(size=(300, 3)) * rng.uniform(1e-6, 2.0, size=(300, 1))
    p1[7] = p0[7]  # a zero-length axis
    length, quat, centre = _placements(p0, p1)
    for i in range(len(p0)):
        d = p1[i] - p0[i]
        alone = float(np.sqrt(d @ d))
        assert length[i] == alone
        np.testing.assert_array_equal(centre[i], 0.5 * (p0[i] + p1[i]))
        if alone == 0.0:
            np.testing.assert_array_equal(quat[i], [1.0, 0.0, 0.0, 0.0])
            continue
        u = d / alone
        u = -u if u[2] < 0.0 else u
        q = np.array([1.0 + u[2], -u[1], u[0], 0.0])
        np.testing.assert_array_equal(quat[i], q / np.linalg.norm(q))
        w, x, y, z = quat[i]
        rot_z = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        np.testing.assert_allclose(rot_z, u, atol=1e-12)
