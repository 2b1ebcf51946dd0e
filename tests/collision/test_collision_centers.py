"""Zone centres moved out of wood with every apple still in reach."""

import numpy as np
import pytest

from orchard.collision import CapsuleChecker, FclScene, relocate_center
from orchard.errors import InputError

BETA = 1.0
TRUNK = (np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 3.0]]), np.array([0.08]))


def _apples() -> np.ndarray:
    rng = np.random.default_rng(4)
    d = rng.normal(size=(12, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.array([0.05, 0.0, 1.5]) + d * rng.uniform(0.1, 0.2, (12, 1))


@pytest.mark.parametrize("kind", ["numpy", "fcl"])
def test_centre_in_trunk_moves_out_keeping_apples_in_reach(kind: str) -> None:
    checker = (
        CapsuleChecker(*TRUNK, 0.1) if kind == "numpy" else FclScene(*TRUNK, sphere_radius_m=0.1)
    )
    apples = _apples()
    centre = np.array([0.0, 0.0, 1.5])  # on the trunk axis
    assert not checker.point_free(centre)
    fix = relocate_center(centre, apples, BETA, checker, seed=0)
    assert fix.feasible and fix.moved
    assert np.linalg.norm(apples - fix.center, axis=1).max() <= BETA / 2 + 1e-9
    ref = CapsuleChecker(*TRUNK, 0.1)
    assert ref.point_free(fix.center)
    assert fix.shift_m == pytest.approx(np.linalg.norm(fix.center - centre))
    # nearest free point is just outside radius 0.18 from the axis
    assert 0.18 < fix.shift_m < 0.2
    again = relocate_center(centre, apples, BETA, checker, seed=0)
    assert np.array_equal(again.center, fix.center)


def test_free_centre_stays() -> None:
    checker = CapsuleChecker(*TRUNK, 0.1)
    centre = np.array([0.3, 0.0, 1.5])
    fix = relocate_center(centre, _apples(), BETA, checker)
    assert fix.feasible and not fix.moved and fix.shift_m == 0.0
    assert np.array_equal(fix.center, centre)


def test_z_range_is_respected() -> None:
    checker = CapsuleChecker(*TRUNK, 0.1)
    apples = _apples()
    centre = np.array([0.3, 0.0, 1.5])
    fix = relocate_center(centre, apples, BETA, checker, z_range_m=(1.7, 2.5))
    assert fix.feasible and fix.moved
    assert 1.7 <= fix.center[2] <= 2.5
    assert np.linalg.norm(apples - fix.center, axis=1).max() <= BETA / 2 + 1e-9


def test_no_free_point_in_reach_is_infeasible() -> None:
    # apples on both sides of a thick trunk, just beta apart: the only centre is in the wood
    trunk = (np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 3.0]]), np.array([0.3]))
    apples = np.array([[-0.49, 0.0, 1.5], [0.49, 0.0, 1.5]])
    fix = relocate_center(np.array([0.0, 0.0, 1.5]), apples, BETA, CapsuleChecker(*trunk, 0.1))
    assert not fix.feasible and not fix.moved


def test_bad_beta_is_rejected() -> None:
    with pytest.raises(InputError, match="-1.0"):
        relocate_center(np.zeros(3), _apples(), -1.0, CapsuleChecker(*TRUNK, 0.1))
