import numpy as np

from orchard.world import greedy_non_overlapping, segment_distance, wood_gap


def test_segment_distance_hand_cases() -> None:
    a = np.array([[0.0, 0, 0]] * 4)
    b = np.array([[1.0, 0, 0]] * 3 + [[0.0, 0, 0]])
    p = np.array([[0.5, 2, 0], [-3.0, 4, 0], [4.0, 0, 0], [0.0, 0, 2]])
    assert np.allclose(segment_distance(p, a, b), [2.0, 5.0, 3.0, 2.0])


def test_wood_gap_agrees_with_brute_force() -> None:
    rng = np.random.default_rng(0)
    p0 = rng.uniform(-1, 1, (40, 3))
    p1 = p0 + rng.normal(0, 0.3, (40, 3))
    cap_r = rng.uniform(0.01, 0.05, 40)
    c = rng.uniform(-1.2, 1.2, (500, 3))
    r = rng.uniform(0.03, 0.04, 500)
    gap = wood_gap(c, r, p0, p1, cap_r)
    brute = np.array(
        [
            np.min(segment_distance(np.repeat(ci[None], 40, 0), p0, p1) - cap_r - ri)
            for ci, ri in zip(c, r, strict=True)
        ]
    )
    near = brute < 0.0
    assert near.any() and (~near).any()
    assert np.allclose(gap[near], brute[near])
    assert np.all(gap[~near] >= 0.0)
    assert np.all((gap >= 0) == (brute >= 0))


def test_greedy_keeps_order_and_never_overlaps() -> None:
    c = np.array([[0.0, 0, 0], [0.05, 0, 0], [0.2, 0, 0], [0.26, 0, 0], [1.0, 0, 0]])
    r = np.full(5, 0.04)
    assert greedy_non_overlapping(c, r, 10).tolist() == [0, 2, 4]
    assert greedy_non_overlapping(c, r, 2).tolist() == [0, 2]
    assert greedy_non_overlapping(c[::-1], r, 10).tolist() == [0, 1, 3]
    # a margin makes touching-distance balls conflict
    touch = np.array([[0.0, 0, 0], [0.0805, 0, 0]])
    assert greedy_non_overlapping(touch, r[:2], 5).tolist() == [0, 1]
    assert greedy_non_overlapping(touch, r[:2], 5, margin_m=0.001).tolist() == [0]
