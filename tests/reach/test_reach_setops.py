"""Coverage-matrix reductions against plain reference implementations."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.reach.setops import drop_near_dominated, unique_rows


def test_unique_rows_by_hand() -> None:
    cov = np.array([[1, 0, 1], [0, 1, 0], [1, 0, 1], [0, 0, 0], [0, 1, 0]], dtype=bool)
    assert unique_rows(cov).tolist() == [0, 1, 3]
    assert unique_rows(np.zeros((0, 3), dtype=bool)).tolist() == []


def test_near_domination_by_hand() -> None:
    # row 1 is inside row 0 (near), row 2 inside row 0 but far away, row 3 unrelated
    cov = np.array([[1, 1, 1, 0], [1, 1, 0, 0], [0, 1, 1, 0], [0, 0, 0, 1]], dtype=bool)
    cands = np.array([[0.0, 0, 0], [0.1, 0, 0], [5.0, 0, 0], [0.2, 0, 0]])
    assert drop_near_dominated(cands, cov, 0.3).tolist() == [0, 2, 3]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reductions_agree_with_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    m, n = 300, 130  # more than 64 columns: several bit words per row
    base = rng.random((40, n)) < 0.2
    cov = base[rng.integers(0, 40, m)] & (rng.random((m, n)) < 0.9)
    first: dict[bytes, int] = {}
    for i, row in enumerate(cov):
        first.setdefault(row.tobytes(), i)
    rows = unique_rows(cov)
    assert rows.tolist() == sorted(first.values())
    sub, cands = cov[rows], rng.uniform(0.0, 1.0, size=(len(rows), 3))
    keep = drop_near_dominated(cands, sub, 0.4)
    near = np.linalg.norm(cands[:, None] - cands[None], axis=2) <= 0.4
    inside = ~np.any(sub[:, None, :] & ~sub[None, :, :], axis=2)  # inside[i, j]: i in j
    np.fill_diagonal(inside, False)
    want = np.flatnonzero(~np.any(inside & near, axis=1))
    assert len(want) < len(rows)  # the case holds dominated sets
    assert keep.tolist() == want.tolist()
