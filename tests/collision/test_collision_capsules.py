"""Exact numpy capsule geometry: hand-solved distances and a dense-sampling cross-check."""

import numpy as np
import pytest

from orchard.collision import CapsuleChecker, point_segment_distance, segment_segment_distance
from orchard.errors import InputError


def _seg(*pts: list[float]) -> list[np.ndarray]:
    return [np.array(p, dtype=float) for p in pts]


def test_segment_distance_hand_cases() -> None:
    a0, a1 = _seg([0, 0, 0], [1, 0, 0])
    # crossing at right angles, 2 apart in z
    assert segment_segment_distance(a0, a1, *_seg([0.5, -1, 2], [0.5, 1, 2])) == pytest.approx(2)
    # parallel, overlapping
    assert segment_segment_distance(a0, a1, *_seg([0.2, 1, 0], [3, 1, 0])) == pytest.approx(1)
    # parallel, disjoint along the axis: end to end
    assert segment_segment_distance(a0, a1, *_seg([2, 1, 0], [3, 1, 0])) == pytest.approx(
        np.sqrt(2)
    )
    # collinear, touching
    assert segment_segment_distance(a0, a1, *_seg([1, 0, 0], [2, 0, 0])) == pytest.approx(0)
    # degenerate: point vs segment and point vs point
    assert segment_segment_distance(a0, a1, *_seg([0.5, 3, 4], [0.5, 3, 4])) == pytest.approx(5)
    assert segment_segment_distance(a0, a0, *_seg([0, 3, 4], [0, 3, 4])) == pytest.approx(5)
    assert point_segment_distance(np.array([2.0, 0, 0]), a0, a1) == pytest.approx(1)


def test_segment_distance_matches_dense_sampling() -> None:
    rng = np.random.default_rng(3)
    n = 300
    a0, a1, b0, b1 = (rng.normal(size=(n, 3)) for _ in range(4))
    b1[:20] = b0[:20]  # some degenerate segments
    exact = segment_segment_distance(a0, a1, b0, b1)
    t = np.linspace(0.0, 1.0, 201)
    pa = a0[:, None] + t[None, :, None] * (a1 - a0)[:, None]
    pb = b0[:, None] + t[None, :, None] * (b1 - b0)[:, None]
    sampled = np.linalg.norm(pa[:, :, None] - pb[:, None, :], axis=3).min(axis=(1, 2))
    assert np.all(exact <= sampled + 1e-12)
    assert np.all(sampled - exact < 0.02)


def test_capsule_checker_counts_and_touching() -> None:
    ck = CapsuleChecker([[0, 0, 0]], [[0, 0, 1]], [0.1], sphere_radius_m=0.2)
    assert not ck.point_free(np.array([0.3, 0, 0.5]))  # exactly touching counts as a hit
    assert ck.point_free(np.array([0.3 + 1e-9, 0, 0.5]))
    assert not ck.segment_free(np.array([1, 0, 0.5]), np.array([-1, 0, 0.5]))
    assert ck.segment_free(np.array([1, 0, 2]), np.array([-1, 0, 2]))
    assert (ck.n_point_checks, ck.n_segment_checks) == (2, 2)
    many = ck.segments_free(
        np.array([[1, 0, 0.5], [1, 0, 2]]), np.array([[-1, 0, 0.5], [-1, 0, 2]])
    )
    assert many.tolist() == [False, True]


def test_capsule_checker_rejects_bad_input() -> None:
    with pytest.raises(InputError, match="-0.5"):
        CapsuleChecker([[0, 0, 0]], [[0, 0, 1]], [-0.5], sphere_radius_m=0.1)
    with pytest.raises(InputError, match="differ in length"):
        CapsuleChecker([[0, 0, 0]], [[0, 0, 1], [1, 1, 1]], [0.1, 0.1], sphere_radius_m=0.1)
