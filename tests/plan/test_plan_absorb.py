"""Small zones whose apples other zones can pick are dropped; others stay."""

from __future__ import annotations

import numpy as np

from orchard.collision import FclScene
from orchard.reach.zone_fix import WorkZone, absorb_small_zones

APPLES = np.array([[0.0, 0.0, 1.0], [0.3, 0.0, 1.0], [0.6, 0.0, 1.0]])
RADII = np.full(3, 0.04)


def _zones() -> list[WorkZone]:
    # zone 0 picks apples 0 and 1 from x = 0.1; zone 1 picks apple 2 from x = 0.8
    return [
        WorkZone(np.array([0.1, -0.4, 1.0]), np.array([0, 1])),
        WorkZone(np.array([0.8, -0.4, 1.0]), np.array([2])),
    ]


def _scene(p0: list[list[float]], p1: list[list[float]], r: list[float]) -> FclScene:
    return FclScene(
        np.array(p0).reshape(-1, 3), np.array(p1).reshape(-1, 3), np.array(r), sphere_radius_m=0.04
    )


def test_a_zone_whose_apple_another_zone_reaches_is_dropped() -> None:
    free = _scene([[5.0, 5.0, 0.0]], [[5.0, 5.0, 1.0]], [0.05])  # wood far away
    kept, dropped = absorb_small_zones(APPLES, RADII, _zones(), 1.7, free, 0.04, 0.05)
    assert dropped == 1
    assert len(kept) == 1 and kept[0].apples.tolist() == [0, 1, 2]


def test_a_zone_is_kept_when_the_other_approach_is_blocked() -> None:
    # a post between zone 0's centre and apple 2 blocks the arm; zone 1 reaches it freely
    post = _scene([[0.45, -0.2, 0.0]], [[0.45, -0.2, 2.0]], [0.05])
    kept, dropped = absorb_small_zones(APPLES, RADII, _zones(), 1.7, post, 0.04, 0.05)
    assert dropped == 0
    assert [z.apples.tolist() for z in kept] == [[0, 1], [2]]


def test_nothing_is_dropped_beyond_reach() -> None:
    free = _scene([[5.0, 5.0, 0.0]], [[5.0, 5.0, 1.0]], [0.05])
    kept, dropped = absorb_small_zones(APPLES, RADII, _zones(), 0.6, free, 0.04, 0.05)
    assert dropped == 0 and len(kept) == 2
