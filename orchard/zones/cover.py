"""Method "cover": zones from a set cover over many candidate ball centres.

Candidates: every apple, a grid over the apples' bounding box (spacing
``beta/6``, lattice offset drawn from ``seed``), midpoints of each apple with
its nearest neighbours within ``beta/2``, and any extra centres given (the
HOPP zones' ball centres). Each candidate covers the apples within ``beta/2``.

1. LP relaxation with a certified dual bound (``setcover.lp_bound``).
2. Heuristic cover: the better of LP rounding and greedy; each apple joins its
   nearest chosen centre; the local search (``localsearch.improve_zones``)
   empties and merges zones, giving ``local_k``.
3. If the LP bound does not already show ``local_k`` minimal over the
   candidates, the node-limited ILP looks for a cover with fewer sets (only
   sets that reduced-cost fixing keeps; skipped above ``max_ilp_sets``); a
   cover it finds goes through the same assignment and local search.

Coverage matrices with more than ``max_lp_nnz`` entries (thousands of apples)
skip steps 1 and 3: greedy plus local search only.

``optimal`` means no cover by candidate balls has fewer zones than the result
(the local search can go below the candidate optimum, never above it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from orchard.zones.coverage import (
    close_pair_midpoints,
    coverage_matrix,
    grid_centers,
)
from orchard.zones.kmeans import compact_labels
from orchard.zones.localsearch import DEFAULT_IMPROVE_CHECKS, improve_zones
from orchard.zones.setcover import (
    DEFAULT_MAX_ILP_SETS,
    DEFAULT_NODE_LIMIT,
    DEFAULT_TIME_LIMIT_S,
    exact_cover,
    greedy_cover,
    lp_bound,
    round_cover,
)

GRID_FRACTION = 1.0 / 6.0  # grid spacing as a fraction of beta
DEFAULT_MAX_LP_NNZ = 200_000  # larger coverage matrices skip the LP and the ILP


@dataclass(frozen=True, eq=False)
class CoverResult:
    """Labels (n,) numbered by smallest apple index, and how they were found."""

    labels: np.ndarray
    optimal: bool  # no cover by candidate balls uses fewer zones than k
    lp_bound: float  # certified LP lower bound over the candidate balls (0: LP skipped)
    n_candidates: int  # distinct candidate sets
    greedy_k: int
    rounding_k: int
    local_k: int  # zones after the local search on the better heuristic cover
    ilp_k: int  # size of the smaller cover the ILP found (0: none found or not run)
    ilp_ran: bool
    ilp_sets: int  # candidate sets left for the ILP after reduced-cost fixing


def _candidates(xyz: np.ndarray, beta_m: float, seed: int, extra: np.ndarray) -> np.ndarray:
    rng = np.random.default_rng(seed)
    spacing = beta_m * GRID_FRACTION
    grid = grid_centers(xyz, spacing, rng.uniform(0.0, spacing, size=3))
    mids = close_pair_midpoints(xyz, beta_m / 2.0, cKDTree(xyz))
    return np.vstack([extra.reshape(-1, 3), xyz, grid, mids])


def cover_zones(
    xyz: np.ndarray,
    beta_m: float,
    extra_centers: np.ndarray | None = None,
    seed: int = 0,
    node_limit: int = DEFAULT_NODE_LIMIT,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    max_ilp_sets: int = DEFAULT_MAX_ILP_SETS,
    improve_checks: int = DEFAULT_IMPROVE_CHECKS,
    max_lp_nnz: int = DEFAULT_MAX_LP_NNZ,
) -> CoverResult:
    """Zone the apples ``xyz`` (n, 3) into balls of diameter ``beta_m`` by set cover."""
    pts = np.asarray(xyz, dtype=np.float64)
    radius = beta_m / 2.0
    extra = np.zeros((0, 3)) if extra_centers is None else np.asarray(extra_centers, np.float64)
    cands = _candidates(pts, beta_m, seed, extra)
    mat, keep = coverage_matrix(cKDTree(pts), len(pts), cands, radius)
    greedy = greedy_cover(mat)
    if mat.nnz > max_lp_nnz:  # too large for the LP: greedy and local search only
        labels = improve_zones(
            pts, _assign(pts, cands[keep[greedy]], radius), beta_m, improve_checks
        )
        return CoverResult(
            labels=labels,
            optimal=False,
            lp_bound=0.0,
            n_candidates=mat.shape[0],
            greedy_k=len(greedy),
            rounding_k=0,
            local_k=int(labels.max()) + 1,
            ilp_k=0,
            ilp_ran=False,
            ilp_sets=0,
        )
    bound = lp_bound(mat)
    rounded = round_cover(mat, bound.x)
    incumbent = rounded if len(rounded) <= len(greedy) else greedy
    labels = improve_zones(
        pts, _assign(pts, cands[keep[incumbent]], radius), beta_m, improve_checks
    )
    local_k = int(labels.max()) + 1
    sol = exact_cover(
        mat,
        local_k,
        bound,
        node_limit=node_limit,
        time_limit_s=time_limit_s,
        max_ilp_sets=max_ilp_sets,
    )
    if sol.rows is not None:
        better = _assign(pts, cands[keep[sol.rows]], radius)
        better = improve_zones(pts, better, beta_m, improve_checks)
        if better.max() < labels.max():
            labels = better
    return CoverResult(
        labels=labels,
        optimal=sol.optimal,
        lp_bound=bound.value,
        n_candidates=mat.shape[0],
        greedy_k=len(greedy),
        rounding_k=len(rounded),
        local_k=local_k,
        ilp_k=0 if sol.rows is None else len(sol.rows),
        ilp_ran=sol.ilp_ran,
        ilp_sets=sol.ilp_sets,
    )


def _assign(xyz: np.ndarray, centres: np.ndarray, radius: float) -> np.ndarray:
    """Each apple to its nearest chosen centre (one that covers it), zones renumbered."""
    dist, labels = cKDTree(centres).query(xyz)
    if not np.all(dist <= radius * (1 + 1e-12)):  # pragma: no cover - guarded by the cover
        raise AssertionError("set cover left an apple uncovered")
    return compact_labels(labels.astype(np.int64))
