"""cover_zones directly: LP/ILP path and the greedy-only path for large inputs."""

from __future__ import annotations

import numpy as np
import pytest
from zones_clouds import shell_cloud

from orchard.zones.ball import min_enclosing_ball
from orchard.zones.cover import cover_zones


def _max_radius(xyz: np.ndarray, labels: np.ndarray) -> float:
    return max(min_enclosing_ball(xyz[labels == z]).radius_m for z in range(labels.max() + 1))


@pytest.mark.parametrize("max_lp_nnz", [0, 10**9])
def test_paths_give_valid_zones(max_lp_nnz: int) -> None:
    pts = shell_cloud(100, (0.9, 0.6, 1.0), seed=8)
    res = cover_zones(pts, 0.8, max_lp_nnz=max_lp_nnz)
    assert _max_radius(pts, res.labels) <= 0.4 + 1e-9
    assert res.labels.max() + 1 <= res.greedy_k
    if max_lp_nnz == 0:
        assert not res.optimal and res.lp_bound == 0.0 and not res.ilp_ran
    else:
        assert res.lp_bound >= 1.0 - 1e-9  # at least one zone, certified


def test_extra_centres_bound_the_count() -> None:
    # two tight clusters: the two cluster centres as extra candidates give k = 2
    rng = np.random.default_rng(1)
    pts = np.vstack(
        [rng.normal(scale=0.05, size=(20, 3)), rng.normal(scale=0.05, size=(20, 3)) + 1]
    )
    res = cover_zones(pts, 0.6, extra_centers=np.array([[0.0, 0, 0], [1.0, 1, 1]]))
    assert res.labels.max() + 1 == 2 and res.optimal
