"""Degenerate geometry in bounded memory: many apples at one point, apples far apart.

The memory bound is checked for real: each case runs in a child process whose
address space is limited to 2 GiB (the old code needed 16.9 GB and 328 GiB).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.zones import coverage
from orchard.zones.coverage import grid_centers
from orchard.zones.hk import hegselmann_krause

ROOT = Path(__file__).resolve().parents[2]
LIMIT_BYTES = 2 << 30


def run_limited(code: str) -> str:
    """Run ``code`` in a fresh interpreter limited to 2 GiB of address space; its stdout."""
    prelude = (
        f"import resource\nresource.setrlimit(resource.RLIMIT_AS, ({LIMIT_BYTES}, {LIMIT_BYTES}))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"},
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def test_100k_apples_at_one_point_are_one_opinion_within_2_gib() -> None:
    out = run_limited(
        """
        import numpy as np
        from orchard.zones.hk import hegselmann_krause
        res = hegselmann_krause(np.tile([0.2, -0.1, 1.5], (100_000, 1)), 0.85)
        print(res.k, int(res.labels.max()), res.converged)
        """
    )
    assert out.split() == ["1", "0", "True"]


def test_duplicates_weigh_like_their_count() -> None:
    """Two copies of a point pull an opinion like two apples: same dynamics as jitter-free
    weights, and each copy gets its point's label."""
    a, b = np.array([0.0, 0.0, 0.0]), np.array([0.6, 0.0, 0.0])
    res = hegselmann_krause(np.array([a, a, a, b]), 1.0)
    assert res.k == 1 and res.labels.tolist() == [0, 0, 0, 0]
    np.testing.assert_allclose(res.centers[0], (3 * a + b) / 4, atol=1e-9)
    far = hegselmann_krause(np.array([a, b + 10, a, b + 10]), 1.0)
    assert far.k == 2 and far.labels.tolist() == [0, 1, 0, 1]


def test_apples_1_km_apart_give_a_small_grid_within_2_gib() -> None:
    out = run_limited(
        """
        import numpy as np
        from orchard.zones.coverage import grid_centers
        from orchard.zones.cover import cover_zones
        xyz = np.array([[0.0, 0.0, 1.0], [1000.0, 1000.0, 1001.0]])
        print(len(grid_centers(xyz, 1.7 / 6, np.array([0.1, 0.05, 0.2]))))
        print(*cover_zones(xyz, 1.7).labels)
        """
    )
    size, labels = out.splitlines()
    assert int(size) <= 2 * (2 * coverage.NEAR_CELLS + 1) ** 3
    assert labels.split() == ["0", "1"]


def test_sparse_grid_holds_every_dense_point_near_an_apple(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    rng = np.random.default_rng(5)
    xyz = np.vstack([rng.uniform(0, 2, (40, 3)), rng.uniform(0, 2, (40, 3)) + [9, 0, 0]])
    spacing, offset = 0.3, np.array([0.1, 0.2, 0.05])
    dense = grid_centers(xyz, spacing, offset)
    monkeypatch.setattr(coverage, "MAX_DENSE_GRID", 0)
    sparse = grid_centers(xyz, spacing, offset)
    assert len(sparse) < len(dense)
    dense_set = {tuple(p) for p in dense}
    assert all(tuple(p) in dense_set for p in sparse)
    reach = (coverage.NEAR_CELLS - 1) * spacing
    gap = np.min(np.linalg.norm(dense[:, None, :] - xyz[None, :, :], axis=2), axis=1)
    near = {tuple(p) for p in dense[gap <= reach]}
    assert near <= {tuple(p) for p in sparse}
    assert np.array_equal(sparse, np.unique(sparse, axis=0))  # sorted like the dense grid


def test_grid_wider_than_the_cap_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(coverage, "MAX_GRID", 1000)
    xyz = np.array([[0.0, 0.0, 0.0], [5000.0, 0.0, 0.0]])
    with pytest.raises(InputError, match="too wide"):
        grid_centers(xyz, 0.3)
