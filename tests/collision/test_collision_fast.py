"""The compiled capsule checker against the numpy reference and FCL."""

from __future__ import annotations

import numpy as np

from orchard.collision import CapsuleChecker, FclScene
from orchard.collision.fast import DEFAULT_MARGIN_M, KernelChecker


def test_kernel_checker_agrees_with_the_reference_up_to_its_margin() -> None:
    rng = np.random.default_rng(3)
    p0 = rng.uniform([-1, -1, 0], [1, 1, 3], size=(40, 3))
    p1 = p0 + rng.normal(scale=0.4, size=(40, 3))
    r = rng.uniform(0.005, 0.08, size=40)
    fast = KernelChecker(p0, p1, r, sphere_radius_m=0.1)
    loose = CapsuleChecker(p0, p1, r, sphere_radius_m=0.1 + DEFAULT_MARGIN_M)
    fcl = FclScene(p0, p1, r, sphere_radius_m=0.1)
    a = rng.uniform([-1.5, -1.5, 0], [1.5, 1.5, 3], size=(300, 3))
    b = a + rng.normal(scale=0.5, size=(300, 3))
    seg = np.array([fast.segment_free(a[i], b[i]) for i in range(len(a))])
    pts = np.array([fast.point_free(x) for x in a])
    assert seg.any() and (~seg).any() and pts.any() and (~pts).any()
    assert np.array_equal(seg, [loose.segment_free(a[i], b[i]) for i in range(len(a))])
    assert np.array_equal(pts, [loose.point_free(x) for x in a])
    assert np.array_equal(fast.segments_free(a, b), seg)
    assert not np.any(seg & ~np.array([fcl.segment_free(a[i], b[i]) for i in range(len(a))]))
    assert fast.n_point_checks == len(a) and fast.n_segment_checks == 2 * len(a)
    # the planners' float entry points: the same answers, counted the same way
    assert [fast.segment_free_xyz(*a[i], *b[i]) for i in range(len(a))] == seg.tolist()
    assert [fast.point_free_xyz(*x) for x in a] == pts.tolist()
    assert fast.n_point_checks == 2 * len(a) and fast.n_segment_checks == 3 * len(a)


def test_mesh_kernel_checker_agrees_with_fcl_on_mesh_and_capsules() -> None:
    # a closed box trunk (mesh) and a capsule branch: points and sweeps, including
    # spheres wholly inside the box (no surface touched, still wood)
    import trimesh

    from orchard.collision.fast import MeshKernelChecker

    box = trimesh.creation.box(extents=[0.3, 0.3, 2.0]).apply_translation([0.0, 0.0, 1.0])
    v, f = np.asarray(box.vertices), np.asarray(box.faces)
    p0, p1, r = np.array([[0.5, -1.0, 1.5]]), np.array([[0.5, 1.0, 1.5]]), np.array([0.04])
    scene = FclScene(p0, p1, r, v, f, sphere_radius_m=0.05)
    fast = MeshKernelChecker(p0, p1, r, v, f, scene, sphere_radius_m=0.05)
    rng = np.random.default_rng(2)
    a = rng.uniform([-0.8, -0.8, 0.0], [0.8, 0.8, 2.2], (400, 3))
    b = a + rng.normal(size=(400, 3)) * 0.3
    inside = np.array([[0.0, 0.0, 1.0]])
    pts = np.vstack([a, inside])
    assert not fast.point_free(inside[0]) and not scene.point_free(inside[0])
    got = np.array([fast.point_free(x) for x in pts])
    want = np.array([scene.point_free(x) for x in pts])
    assert got.any() and (~got).any()
    assert np.array_equal(got, want)
    got_s = fast.segments_free(a, b)
    want_s = np.array([scene.segment_free(p, q) for p, q in zip(a, b, strict=True)])
    assert np.array_equal(got_s, want_s)
    # the float entry points ask the mesh too (not only the capsules)
    assert [fast.point_free_xyz(*x) for x in pts] == want.tolist()
    assert [fast.segment_free_xyz(*p, *q) for p, q in zip(a, b, strict=True)] == want_s.tolist()
