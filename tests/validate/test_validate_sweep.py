"""The validator's grid sweeps against python-fcl's, on a tree's wood.

``MeshSweeper`` answers from exact segment-to-triangle distances over a grid and asks
python-fcl only for distances beyond its cap; ``FclSweeper`` answers everything with
python-fcl. On random segments around a tree they agree: distances to FCL's accuracy,
and every sweep the same except within that accuracy of touching.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchard.validate.sweep import DISTANCE_CAP_M, FclSweeper, MeshSweeper
from orchard.world import load_world
from orchard.world.export import wood_arrays

FCL_ACCURACY_M = 1e-7  # python-fcl's segment distances, measured within 1e-9


@pytest.fixture(scope="module")
def wood() -> tuple[np.ndarray, np.ndarray]:
    return wood_arrays(load_world("tall-spindle-tree").trees[0])


def _segments(wood: tuple[np.ndarray, np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    v, _ = wood
    rng = np.random.default_rng(5)
    lo, hi = v.min(axis=0), v.max(axis=0)
    a = rng.uniform(lo - 0.4, hi + 0.4, size=(n, 3))
    return a, a + rng.normal(scale=0.4, size=(n, 3))


def test_distances_agree_with_fcl(wood: tuple[np.ndarray, np.ndarray]) -> None:
    grid, ref = MeshSweeper(*wood), FclSweeper(*wood)
    a, b = _segments(wood, 600)
    got = np.array([grid.segment_distance(x, y) for x, y in zip(a, b, strict=True)])
    want = np.array([ref.segment_distance(x, y) for x, y in zip(a, b, strict=True)])
    assert np.all(np.abs(got - want) <= FCL_ACCURACY_M)
    near = want < DISTANCE_CAP_M
    assert 50 < near.sum() < len(want)  # both the grid's answers and FCL's were asked
    assert (want == 0.0).sum() > 10 and np.all(got[want == 0.0] == 0.0)  # crossings
    # below the cap the grid alone answers: python-fcl is never built for them
    only_grid = MeshSweeper(*wood)
    capped = only_grid.distances_below_cap(a[near], b[near])
    assert np.all(np.abs(capped - want[near]) <= FCL_ACCURACY_M)
    assert np.all(only_grid.distances_below_cap(a[~near], b[~near]) == math.inf)
    assert only_grid._fcl is None  # noqa: SLF001


def test_a_distance_beyond_the_cap_is_not_measured_when_a_nearer_one_is_known(
    wood: tuple[np.ndarray, np.ndarray],
) -> None:
    sweeper = MeshSweeper(*wood)
    v, _ = wood
    far = v.max(axis=0) + 1.0  # a segment 1 m clear of the wood's box
    assert sweeper.segment_distance(far, far + 0.1, below=0.05) == math.inf
    assert sweeper._fcl is None  # noqa: SLF001 - python-fcl was not needed
    d = sweeper.segment_distance(far, far + 0.1)
    assert d == pytest.approx(FclSweeper(*wood).segment_distance(far, far + 0.1), abs=1e-9)
    assert d > 1.0


@pytest.mark.parametrize("radius_m", [0.02, 0.2, 0.5])
def test_sweeps_agree_with_fcl(wood: tuple[np.ndarray, np.ndarray], radius_m: float) -> None:
    grid, ref = MeshSweeper(*wood), FclSweeper(*wood)
    a, b = _segments(wood, 600)
    got = np.array([grid.segment_hits(x, y, radius_m) for x, y in zip(a, b, strict=True)])
    want = np.array([ref.segment_hits(x, y, radius_m) for x, y in zip(a, b, strict=True)])
    dist = np.array([ref.segment_distance(x, y) for x, y in zip(a, b, strict=True)])
    settled = np.abs(dist - radius_m) > FCL_ACCURACY_M
    assert np.array_equal(got[settled], want[settled])
    assert 0 < got.sum() < len(got)


def test_an_empty_mesh_is_never_touched() -> None:
    sweeper = MeshSweeper(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    a, b = np.zeros(3), np.ones(3)
    assert not sweeper.segment_hits(a, b, 1.0)
    assert sweeper.segment_distance(a, b) == math.inf
