"""Method 2 (nearest-unpicked-apple walk) on hand-counted cases."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.tours import method2, method2_runs


def _line(xs: list[float]) -> np.ndarray:
    return np.array([[x, 0.0, 0.0] for x in xs])


def test_walk_on_a_line_crosses_zones_a_known_number_of_times():
    # x:      0    1    2.5  3.2  5    6
    # zone:   2    2    0    0    1    1   (centres at 0.5, 2.85, 5.5)
    xyz = _line([0.0, 1.0, 2.5, 3.2, 5.0, 6.0])
    labels = np.array([2, 2, 0, 0, 1, 1])
    centers = _line([2.85, 5.5, 0.5])
    run = method2(xyz, labels, centers, start=2)
    # 2.5 -> 3.2 (0.7) -> 5 (1.8) -> 6 (1.0) -> 1 (5.0) -> 0 (1.0)
    assert run.order.tolist() == [2, 3, 4, 5, 1, 0]
    assert run.zone_changes == 2
    assert run.arm_path_m == pytest.approx(9.5)
    assert run.shoulder_path_m == pytest.approx((5.5 - 2.85) + (5.5 - 0.5))


def test_ties_go_to_the_lowest_index():
    run = method2(_line([0.0, 2.0, 1.0]), np.array([0, 1, 0]), _line([0.5, 2.0]), start=2)
    assert run.order.tolist() == [2, 0, 1]
    assert run.zone_changes == 1
    assert run.shoulder_path_m == pytest.approx(1.5)


def test_single_apple_and_one_zone():
    run = method2(_line([1.0]), np.array([0]), _line([1.0]), start=0)
    assert run.order.tolist() == [0] and run.zone_changes == 0
    assert run.arm_path_m == 0.0 and run.shoulder_path_m == 0.0


def test_runs_are_seeded_and_walk_every_apple():
    rng = np.random.default_rng(3)
    xyz = rng.random((50, 3))
    labels = (xyz[:, 0] * 4).astype(np.int64)
    centers = np.array([[(k + 0.5) / 4, 0.5, 0.5] for k in range(4)])
    a = method2_runs(xyz, labels, centers, n_runs=12, seed=5)
    b = method2_runs(xyz, labels, centers, n_runs=12, seed=5)
    assert len(a) == 12
    for ra, rb in zip(a, b, strict=True):
        assert np.array_equal(ra.order, rb.order)
        assert sorted(ra.order.tolist()) == list(range(50))
        assert ra.zone_changes >= 3  # four zones, each entered at least once
    starts = np.random.default_rng(5).integers(0, 50, size=12)
    assert [r.order[0] for r in a] == starts.tolist()


@pytest.mark.parametrize(
    ("labels", "start", "match"),
    [
        (np.array([0, 0, 5]), 0, "labels\\[2\\] = 5"),
        (np.array([0, 0]), 0, "labels must be 3"),
        (np.array([0.0, 0.0, 0.0]), 0, "integer"),
        (np.array([0, 0, 0]), 3, "start must be"),
    ],
)
def test_bad_input(labels, start, match):
    with pytest.raises(InputError, match=match):
        method2(_line([0.0, 1.0, 2.0]), labels, _line([1.0]), start=start)
