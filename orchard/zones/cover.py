"""Method "cover": zones from an exact set cover over many candidate ball centres.

Candidates: every apple, a grid over the apples' bounding box (spacing
``beta/6``, lattice offset drawn from ``seed``), the midpoints of close apple
pairs, and any extra centres given (e.g. the HOPP zones' ball centres, which
guarantees no more zones than HOPP when the ILP is solved). Each candidate
covers the apples within ``beta/2``. A greedy cover is the warm bound, the
set-cover ILP (HiGHS, node-limited) the answer. Each apple joins its nearest
chosen centre (which covers it), every zone is re-centred at its minimum
enclosing ball, and a local search then tries to empty zones by moving their
apples into neighbouring zones whose enclosing ball stays within ``beta/2``.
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


@dataclass(frozen=True, eq=False)
class CoverResult:
    """Labels (n,) numbered by smallest apple index, and how they were found."""

    labels: np.ndarray
    optimal: bool  # no cover of the candidate balls uses fewer zones than the ILP stage's
    lp_bound: float  # certified LP lower bound over the candidate balls
    n_candidates: int  # distinct candidate sets
    greedy_k: int
    rounding_k: int
    ilp_k: int  # zones after the exact stage (before the local search)
    ilp_ran: bool
    ilp_sets: int  # candidate sets left for the ILP after reduced-cost fixing
    removed: int  # zones emptied by the local search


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
) -> CoverResult:
    """Zone the apples ``xyz`` (n, 3) into balls of diameter ``beta_m`` by set cover."""
    pts = np.asarray(xyz, dtype=np.float64)
    radius = beta_m / 2.0
    extra = np.zeros((0, 3)) if extra_centers is None else np.asarray(extra_centers, np.float64)
    cands = _candidates(pts, beta_m, seed, extra)
    mat, keep = coverage_matrix(cKDTree(pts), len(pts), cands, radius)
    bound = lp_bound(mat)
    greedy = greedy_cover(mat)
    rounded = round_cover(mat, bound.x)
    incumbent = rounded if len(rounded) <= len(greedy) else greedy
    sol = exact_cover(
        mat,
        incumbent,
        bound,
        node_limit=node_limit,
        time_limit_s=time_limit_s,
        max_ilp_sets=max_ilp_sets,
    )
    centres = cands[keep[sol.rows]]
    dist, labels = cKDTree(centres).query(pts)
    if not np.all(dist <= radius * (1 + 1e-12)):  # pragma: no cover - guarded by the cover
        raise AssertionError("set cover left an apple uncovered")
    labels = compact_labels(labels.astype(np.int64))
    k_ilp = int(labels.max()) + 1
    labels = improve_zones(pts, labels, beta_m, improve_checks)
    return CoverResult(
        labels=labels,
        optimal=sol.optimal,
        lp_bound=bound.value,
        n_candidates=mat.shape[0],
        greedy_k=len(greedy),
        rounding_k=len(rounded),
        ilp_k=k_ilp,
        ilp_ran=sol.ilp_ran,
        ilp_sets=sol.ilp_sets,
        removed=k_ilp - (int(labels.max()) + 1),
    )
