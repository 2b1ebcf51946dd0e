"""Lower bound: pairwise-far apples need distinct zones."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.spatial.distance import pdist
from zones_clouds import shell_cloud

from orchard.zones.bounds import zone_lower_bound
from orchard.zones.mis import greedy_mis, iterated_local_search, reduce_dominated


def test_line_needs_three() -> None:
    x = np.arange(12) * 0.25  # 0 .. 2.75
    pts = np.column_stack([x, np.zeros(12), np.zeros(12)])
    b = zone_lower_bound(pts, 1.0)
    assert b.value == 3 and b.proved
    assert np.all(pdist(pts[b.witness]) > 1.0)


def test_single_and_coincident() -> None:
    assert zone_lower_bound(np.zeros((1, 3)), 1.0).value == 1
    b = zone_lower_bound(np.zeros((5, 3)), 1.0)
    assert b.value == 1 and b.proved


def test_far_clusters() -> None:
    rng = np.random.default_rng(2)
    pts = np.vstack([rng.normal(scale=0.1, size=(30, 3)) + [3.0 * i, 0, 0] for i in range(4)])
    b = zone_lower_bound(pts, 1.0)
    assert b.value == 4 and b.proved


def test_witness_is_pairwise_far_on_shell() -> None:
    pts = shell_cloud(120, (1.2, 0.8, 1.4), seed=5)
    b = zone_lower_bound(pts, 0.8, seed=3)
    assert b.value == len(b.witness) >= 1
    assert np.all(pdist(pts[b.witness]) > 0.8)
    assert b.value <= b.mis_upper


def _path_adj(n: int) -> csr_matrix:
    i = np.arange(n - 1)
    return csr_matrix((np.ones(2 * (n - 1)), (np.r_[i, i + 1], np.r_[i + 1, i])), shape=(n, n))


def test_mis_helpers_on_path() -> None:
    adj = _path_adj(9)  # MIS of a 9-path has 5 vertices
    keep = reduce_dominated(adj)
    sub = adj[keep][:, keep].tocsr()
    s = iterated_local_search(sub.toarray() > 0, greedy_mis(sub), 50, seed=0)
    assert len(s) == 5
    dense = sub.toarray() > 0
    assert not dense[np.ix_(s, s)].any()


def test_bitset_domination_reduction_agrees_with_the_sparse_one() -> None:
    """Two implementations of one reduction give the same vertices (random geometric
    graphs from sparse to nearly complete, sizes across several 64-bit words)."""
    from orchard.zones.bounds import _adjacency
    from orchard.zones.mis import reduce_dominated_bitset, reduce_dominated_sparse

    rng = np.random.default_rng(11)
    shrunk = 0
    for _ in range(25):
        pts = rng.random((int(rng.integers(2, 220)), 3)) * rng.uniform(0.5, 8.0)
        adj = _adjacency(pts, 1.0)
        want = reduce_dominated_sparse(adj)
        assert reduce_dominated_bitset(adj).tolist() == want.tolist()
        shrunk += len(want) < len(pts)
    assert shrunk > 10  # most cases reduce something
    assert (
        reduce_dominated_bitset(_path_adj(9)).tolist()
        == reduce_dominated_sparse(_path_adj(9)).tolist()
    )


def test_graphs_above_the_bitset_size_are_kept_whole(monkeypatch: pytest.MonkeyPatch) -> None:
    """A dense tree's 5,000 apples: the sparse reduction took minutes; the bound is then
    taken over the whole graph, any independent set of which is as valid."""
    import orchard.zones.mis as mis

    monkeypatch.setattr(mis, "BITSET_MAX", 5)
    assert mis.reduce_dominated(_path_adj(9)).tolist() == list(range(9))
    xyz = np.random.default_rng(0).uniform(0, 3, (40, 3))
    bound = zone_lower_bound(xyz, 1.0)
    assert bound.value >= 1 and bound.value <= bound.mis_upper
