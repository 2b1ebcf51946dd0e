"""The reach oracle against one-by-one exact checks (FCL and the numpy reference)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from orchard.collision import CapsuleChecker, FclScene, reachable_from
from orchard.collision.mesh_kernels import segment_triangle_dist2, sweep_states, triangle_grid
from orchard.reach.oracle import MARGIN_M, ReachOracle

ARM_M = 0.045
STOP_M = 0.05 + ARM_M


def _capsules(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p0 = rng.uniform([-1, -1, 0], [1, 1, 3], size=(n, 3))
    p1 = p0 + rng.normal(scale=0.4, size=(n, 3))
    return p0, p1, rng.uniform(0.005, 0.08, size=n)


def _pairs(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = rng.uniform([-1.5, -1.5, 0.3], [1.5, 1.5, 3.2], size=(n, 3))
    a = s + rng.normal(size=(n, 3)) * rng.uniform(0.05, 0.5, size=(n, 1))
    return s, a, np.full(n, 0.0375)


def _one_by_one(s: np.ndarray, a: np.ndarray, ar: np.ndarray, checker, arm_m: float) -> np.ndarray:
    """The approaches checked one at a time by ``checker`` (the reference answer)."""
    return np.array(
        [
            reachable_from(s[i], a[i : i + 1], ar[i : i + 1], checker, arm_radius_m=arm_m,
                           stem_allowance_m=STOP_M)[0]
            for i in range(len(s))
        ]
    )  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_capsule_oracle_agrees_with_fcl_and_numpy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    p0, p1, r = _capsules(rng, 60)
    scene = FclScene(p0, p1, r, sphere_radius_m=0.12)
    oracle = ReachOracle(p0, p1, r, None, None, scene, arm_radius_m=ARM_M, stop_m=STOP_M)
    s, a, ar = _pairs(rng, 600)
    fast = oracle.clear_approaches(s, a, ar)
    exact = _one_by_one(s, a, ar, scene, ARM_M)
    assert fast.any() and (~fast).any()  # the sample holds both kinds
    assert not np.any(fast & ~exact), "the oracle called clear an approach FCL finds blocked"
    # and it is exact up to its margin (the numpy reference with and without it)
    ref = CapsuleChecker(p0, p1, r, sphere_radius_m=0.12)
    loose = _one_by_one(s, a, ar, ref, ARM_M + MARGIN_M)
    assert np.array_equal(fast, loose)
    free = oracle.free_points(s)
    assert np.array_equal(free, np.array([ref.clearance(x) > 0.12 + MARGIN_M for x in s]))
    assert not np.any(free & ~np.array([scene.point_free(x) for x in s]))


def _capsule_mesh() -> trimesh.Trimesh:
    parts = [
        trimesh.creation.capsule(height=1.5, radius=0.06).apply_translation([x, 0.0, 1.5])
        for x in (-0.4, 0.0, 0.4)
    ]
    return trimesh.util.concatenate(parts)


def _trellis_mesh() -> trimesh.Trimesh:
    # posts and long thin wires: faces metres long and millimetres wide
    parts = [trimesh.creation.cylinder(radius=0.05, height=3.0, sections=12).apply_translation(
        [x, 0.0, 1.5]) for x in (-1.0, 1.0)]  # fmt: skip
    parts += [trimesh.creation.cylinder(radius=0.01, segment=[[-1.0, 0.0, z], [1.0, 0.0, z]],
                                        sections=8) for z in (1.0, 1.8)]  # fmt: skip
    return trimesh.util.concatenate(parts)


@pytest.mark.parametrize("make", [_capsule_mesh, _trellis_mesh])
def test_mesh_oracle_never_calls_a_blocked_approach_clear(make) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(5)
    mesh = make()
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    scene = FclScene(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), v, f, sphere_radius_m=0.1)
    oracle = ReachOracle(
        np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), v, f, scene,
        arm_radius_m=ARM_M, stop_m=STOP_M,
    )  # fmt: skip
    s, a, ar = _pairs(rng, 300)
    s[:, :2] *= 0.5
    fast = oracle.clear_approaches(s, a, ar)
    exact = _one_by_one(s, a, ar, scene, ARM_M)
    assert fast.any() and (~exact).any()  # the sample holds both kinds
    # the distances are exact; only approaches within the margin of the wood go to FCL
    assert np.array_equal(fast, exact)
    free = oracle.free_points(s)
    assert np.array_equal(free, np.array([scene.point_free(x) for x in s]))


def _matrix_reference(oracle: ReachOracle, s: np.ndarray, a: np.ndarray, ar: np.ndarray,
                      reach_m: float) -> np.ndarray:  # fmt: skip
    """``reach_matrix`` asked pair by pair through ``clear_approaches``."""
    ii, jj = np.meshgrid(np.arange(len(s)), np.arange(len(a)), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    ok = oracle.clear_approaches(s[ii], a[jj], ar[jj])
    near = np.linalg.norm(s[ii] - a[jj], axis=1) <= reach_m
    return (ok & near).reshape(len(s), len(a))


@pytest.mark.parametrize("seed", [3, 4])
def test_reach_matrix_is_clear_approaches_within_reach(seed: int) -> None:
    """The per-shoulder kernel (capsules culled per shoulder) gives the pairwise answers."""
    rng = np.random.default_rng(seed)
    p0, p1, r = _capsules(rng, 80)
    scene = FclScene(p0, p1, r, sphere_radius_m=0.12)
    oracle = ReachOracle(p0, p1, r, None, None, scene, arm_radius_m=ARM_M, stop_m=STOP_M)
    s = rng.uniform([-1.5, -1.5, 0.3], [1.5, 1.5, 3.2], size=(70, 3))
    a = rng.uniform([-1.2, -1.2, 0.5], [1.2, 1.2, 3.0], size=(90, 3))
    ar = rng.uniform(0.03, 0.045, size=90)
    got = oracle.reach_matrix(s, a, ar, 0.85)
    want = _matrix_reference(oracle, s, a, ar, 0.85)
    near = np.linalg.norm(s[:, None] - a[None], axis=2) <= 0.85
    assert want.any() and (near & ~want).any()  # clear and blocked pairs within reach
    assert np.array_equal(got, want)


def test_reach_matrix_on_mesh_wood_never_calls_a_blocked_approach_clear() -> None:
    rng = np.random.default_rng(6)
    mesh = trimesh.creation.capsule(height=1.5, radius=0.06).apply_translation([0.0, 0.0, 1.5])
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    none = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
    scene = FclScene(*none, v, f, sphere_radius_m=0.1)
    oracle = ReachOracle(*none, v, f, scene, arm_radius_m=ARM_M, stop_m=STOP_M)
    s = rng.uniform([-0.8, -0.8, 0.5], [0.8, 0.8, 2.5], size=(40, 3))
    a = rng.uniform([-0.5, -0.5, 0.8], [0.5, 0.5, 2.2], size=(50, 3))
    ar = np.full(50, 0.0375)
    got = oracle.reach_matrix(s, a, ar, 0.85)
    ii, jj = np.nonzero(np.linalg.norm(s[:, None] - a[None], axis=2) <= 0.85)
    exact = np.zeros_like(got)
    exact[ii, jj] = _one_by_one(s[ii], a[jj], ar[jj], scene, ARM_M)
    assert exact.any() and (~exact[ii, jj]).any()  # both kinds within reach
    assert not np.any(got & ~exact)
    assert got.sum() >= 0.98 * exact.sum()


def test_segment_triangle_distance_by_hand() -> None:
    # the triangle (0,0,0), (1,0,0), (0,1,0) in the plane z = 0
    tri = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])
    # straight down through the face: crosses it
    assert segment_triangle_dist2(0.2, 0.2, 1.0, 0.2, 0.2, -1.0, tri, 0) == 0.0
    # above the face, parallel to it at height 0.5
    assert np.isclose(segment_triangle_dist2(0.1, 0.1, 0.5, 0.3, 0.2, 0.5, tri, 0), 0.25)
    # beside the hypotenuse, in its plane: distance from (1, 1) to the line x + y = 1
    assert np.isclose(segment_triangle_dist2(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, tri, 0), 0.5)
    # skew to the edge x = 0 at height 0.3, passing 0.2 beyond it: edge to segment
    d2 = segment_triangle_dist2(-0.2, 0.5, -1.0, -0.2, 0.5, 1.0, tri, 0)
    assert np.isclose(d2, 0.04)


def test_degenerate_triangles_are_their_edges_or_points() -> None:
    """Zero-area triangles (repeated vertices, as a mesh stored in float32 far from its
    origin collapses them) are the segment or the point they span, never an error."""
    tri = np.array(
        [
            [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],  # a == b: segment a-c
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],  # b == c: segment a-b
            [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],  # a == c: segment a-b
            [[0.5, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.0, 0.0]],  # a point
        ]
    )
    for t in range(3):  # a point 0.3 above the segment's middle, and one beyond its end
        assert np.isclose(segment_triangle_dist2(0.5, 0.0, 0.3, 0.5, 0.0, 0.3, tri, t), 0.09)
        assert np.isclose(segment_triangle_dist2(1.3, 0.4, 0.0, 1.3, 0.4, 0.0, tri, t), 0.25)
    assert np.isclose(segment_triangle_dist2(0.5, 0.0, 0.3, 0.5, 0.0, 0.3, tri, 3), 0.09)
    assert np.isclose(segment_triangle_dist2(0.0, -1.0, 0.2, 0.0, 1.0, 0.2, tri, 3), 0.29)


@pytest.mark.parametrize("make", [_capsule_mesh, _trellis_mesh])
def test_mesh_sweeps_agree_with_fcl(make) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(9)
    mesh = make()
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    grid = triangle_grid(v[f], 0.1)
    scene = FclScene(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), v, f, sphere_radius_m=0.05)
    a = rng.uniform([-1.2, -0.6, 0.0], [1.2, 0.6, 3.0], (600, 3))
    b = a + rng.normal(size=(600, 3)) * 0.6
    for radius in (0.02, 0.045, 0.1):
        state = sweep_states(grid, a, b, radius, 1e-5)
        fcl_free = np.array(
            [scene.segment_free_radius(p, q, radius) for p, q in zip(a, b, strict=True)]
        )
        assert (state == 1).any() and (state == 0).any()
        assert np.all(fcl_free[state == 1]) and not np.any(fcl_free[state == 0])
        assert (state == -1).sum() <= 2  # only sweeps within the margin stay open
    with pytest.raises(ValueError, match="exceeds"):
        sweep_states(grid, a, b, 0.2, 1e-5)
