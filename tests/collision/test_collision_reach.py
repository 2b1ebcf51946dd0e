"""Arm reach: the straight approach must be clear except near the apple's stem."""

import numpy as np
import pytest

from orchard.collision import CapsuleChecker, FclScene, reachable_from

SHOULDER = np.array([0.0, 0.0, 1.0])
APPLE = np.array([0.6, 0.0, 1.0])
APPLE_R = 0.04
ARM_R = 0.05


def _branch_across(x: float, z: float, r: float) -> tuple[np.ndarray, ...]:
    """A horizontal branch along y at (x, z)."""
    return np.array([[x, -0.5, z]]), np.array([[x, 0.5, z]]), np.array([r])


def _scenes(wood: tuple[np.ndarray, ...]) -> list[object]:
    return [FclScene(*wood, sphere_radius_m=0.1), CapsuleChecker(*wood, 0.1)]


def test_branch_between_shoulder_and_apple_blocks() -> None:
    for scene in _scenes(_branch_across(0.3, 1.0, 0.02)):
        ok = reachable_from(SHOULDER, APPLE[None], APPLE_R, scene, arm_radius_m=ARM_R)  # type: ignore[arg-type]
        assert ok.tolist() == [False]


def test_branch_touching_the_apple_top_is_allowed() -> None:
    r = 0.01
    for scene in _scenes(_branch_across(0.6, 1.0 + APPLE_R + r, r)):
        ok = reachable_from(SHOULDER, APPLE[None], APPLE_R, scene, arm_radius_m=ARM_R)  # type: ignore[arg-type]
        assert ok.tolist() == [True]
        # without the allowance the arm would rub that branch
        strict = reachable_from(
            SHOULDER,
            APPLE[None],
            0.0,
            scene,
            arm_radius_m=ARM_R,
            stem_allowance_m=0.0,  # type: ignore[arg-type]
        )
        assert strict.tolist() == [False]


def test_many_apples_vectorised_and_close_apple() -> None:
    scene = FclScene(*_branch_across(0.3, 1.0, 0.02), sphere_radius_m=0.1)
    apples = np.array([APPLE, [0.6, 0.0, 1.5], [0.03, 0.0, 1.0]])
    ok = reachable_from(
        SHOULDER, apples, np.array([APPLE_R, APPLE_R, APPLE_R]), scene, arm_radius_m=ARM_R
    )
    assert ok.tolist() == [False, True, True]
    assert scene.n_segment_checks == 3
    with pytest.raises(Exception, match="-0.1"):
        reachable_from(SHOULDER, apples, APPLE_R, scene, arm_radius_m=-0.1)
