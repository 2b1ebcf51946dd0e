"""The compiled route timing agrees with the Python it was, float for float."""

from __future__ import annotations

import numpy as np
import pytest
from route_times_reference import route_times_reference

from orchard.fleet.schedule import Neighbours, _route_times


def _instance(rng: np.random.Generator):
    """A random route over ``units`` with random neighbours, some of them committed."""
    units = int(rng.integers(3, 40))
    n = int(rng.integers(1, units + 1))
    route = rng.permutation(units)[:n].astype(np.int64)
    pairs = rng.integers(0, units, size=(int(rng.integers(0, 3 * units)), 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    both = np.unique(np.concatenate([pairs, pairs[:, ::-1]]).reshape(-1, 2), axis=0)
    near = Neighbours(np.searchsorted(both[:, 0], np.arange(units + 1)), both[:, 1].copy())
    stand = np.full((units, 2), np.nan)
    committed = rng.random(units) < 0.5
    start = rng.uniform(0.0, 300.0, size=units)
    stand[committed, 0] = start[committed]
    stand[committed, 1] = start[committed] + rng.uniform(0.0, 80.0, size=committed.sum())
    stand[route] = np.nan  # a route's own units are not yet committed
    drive = rng.uniform(0.0, 30.0, size=n).round(int(rng.integers(0, 3)))  # ties, sometimes
    service = rng.uniform(0.0, 60.0, size=units).round(1)
    floor = rng.uniform(0.0, 200.0, size=n) * (rng.random(n) < 0.2)
    deadline = float(rng.uniform(200.0, 3000.0)) if rng.random() < 0.3 else np.inf
    return route, drive, service, near, stand, deadline, floor


@pytest.mark.parametrize("seed", range(8))
def test_compiled_route_times_agree_with_the_python_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    gave_up = waited = 0
    for _ in range(150):
        route, drive, service, near, stand, deadline, floor = _instance(rng)
        got = _route_times(route, drive, service, near, stand, deadline, floor.copy())
        want = route_times_reference(route, drive, service, near, stand, deadline, floor.copy())
        if want is None:
            assert got is None
            gave_up += 1
            continue
        assert got is not None
        assert got[0].tolist() == want[0].tolist() and got[1].tolist() == want[1].tolist()
        waited += bool(np.any(got[1][1:] > got[0][:-1] + service[route][:-1]))
    assert gave_up > 0 and waited > 0  # both kinds of route were met
