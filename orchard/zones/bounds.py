"""Certified lower bound on the number of zones.

Two apples farther than ``beta`` apart never share a zone (a ball of diameter
``beta`` holds no such pair), so a set of apples that are pairwise farther
than ``beta`` apart needs that many distinct zones: any independent set of the
graph joining apples within ``beta`` of each other is a lower bound, and the
maximum independent set (MIS) is the best bound of this kind.

Steps: exact domination reduction of the graph (keeps the MIS size), greedy
minimum-degree MIS, iterated (1,2)-swap local search (seeded), then a clique
LP whose certified dual value bounds the MIS from above (cliques: the apples
inside balls of radius ``beta/2`` centred on apples, plus balls on the
midpoints of edges those miss, so every edge lies in some clique). When the
LP does not settle it and the reduced graph is small enough, the node-limited
MIS ILP (``scipy.optimize.milp``) runs; its incumbent, if larger, becomes the
bound.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix, vstack
from scipy.spatial import cKDTree

from orchard.zones.coverage import coverage_matrix
from orchard.zones.mis import greedy_mis, iterated_local_search, reduce_dominated

DEFAULT_NODE_LIMIT = 1_000
DEFAULT_TIME_LIMIT_S = 60.0  # safety valve only; the node limit is the budget
DEFAULT_ILS_ITERATIONS = 100
DEFAULT_MAX_ILP_APPLES = 150  # reduced graphs larger than this skip the ILP
DEFAULT_MAX_LP_APPLES = 400  # reduced graphs larger than this skip the clique LP too
_DENSE_MAX = 4_000  # local search only on reduced graphs up to this size
_TOL_M = 2e-9  # pairs up to beta + this may share a zone (zone radius tolerance 1e-9)


@dataclass(frozen=True, eq=False)
class ZoneBound:
    """``value`` zones are needed: ``witness`` holds that many pairwise-far apples."""

    value: int
    witness: np.ndarray  # apple indices, pairwise farther than beta apart, ascending
    proved: bool  # no larger pairwise-far set exists
    mis_upper: int  # upper bound on the size of any pairwise-far set
    ilp_ran: bool


def _adjacency(xyz: np.ndarray, beta_m: float) -> csr_matrix:
    n = len(xyz)
    pairs = cKDTree(xyz).query_pairs(beta_m + _TOL_M, output_type="ndarray")
    rows = np.r_[pairs[:, 0], pairs[:, 1]]
    cols = np.r_[pairs[:, 1], pairs[:, 0]]
    return csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))


def _cliques(xyz: np.ndarray, beta_m: float) -> csr_matrix:
    """0/1 rows: apple sets inside balls of radius beta/2 that together hold every edge.

    Balls centred on the apples first; each edge no such ball holds gets the
    ball centred on its midpoint (which holds both ends).
    """
    tree = cKDTree(xyz)
    n = len(xyz)
    radius = beta_m / 2.0 + _TOL_M / 2.0
    own, _ = coverage_matrix(tree, n, xyz, radius)
    pairs = tree.query_pairs(beta_m + _TOL_M, output_type="ndarray")
    if len(pairs) == 0:
        return own
    together = (own.T @ own).tocsr()
    held = np.asarray(together[pairs[:, 0], pairs[:, 1]]).ravel() > 0
    loose = pairs[~held]
    if len(loose) == 0:
        return own
    mids, _ = coverage_matrix(tree, n, 0.5 * (xyz[loose[:, 0]] + xyz[loose[:, 1]]), radius)
    return vstack([own, mids]).tocsr()


def _clique_lp_upper(cliques: csr_matrix) -> float:
    """Certified upper bound on the MIS: a feasible dual of ``max 1.y : cliques y <= 1``."""
    from scipy.optimize import linprog  # on first use: workers planning trees rarely need it

    m, n = cliques.shape
    res = linprog(-np.ones(n), A_ub=cliques, b_ub=np.ones(m), bounds=(0.0, None), method="highs")
    if res.status != 0 or res.x is None:
        return float(n)
    z = np.maximum(-np.asarray(res.ineqlin.marginals, dtype=np.float64), 0.0)
    cover = np.asarray(cliques.T @ z).ravel()
    low = float(cover.min()) if cover.size else 1.0
    if low <= 0.0:
        return float(n)
    if low < 1.0:
        z = z / low
    return float(z.sum())


def _mis_ilp(
    cliques: csr_matrix, node_limit: int, time_limit_s: float
) -> tuple[np.ndarray | None, bool, float]:
    from scipy.optimize import Bounds, LinearConstraint, OptimizeWarning, milp  # first use

    n = cliques.shape[1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        res = milp(
            c=-np.ones(n),
            constraints=LinearConstraint(cliques, lb=-np.inf, ub=1.0),
            integrality=np.ones(n),
            bounds=Bounds(0.0, 1.0),
            options={
                "node_limit": int(node_limit),
                "time_limit": float(time_limit_s),
                "mip_rel_gap": 0.0,
            },
        )
    dual = getattr(res, "mip_dual_bound", None)
    upper = float(-dual) if dual is not None and np.isfinite(dual) else float(n)
    if res.x is None:
        return None, False, upper
    return np.flatnonzero(res.x > 0.5).astype(np.int64), res.status == 0, upper


def zone_lower_bound(
    xyz: np.ndarray,
    beta_m: float,
    seed: int = 0,
    node_limit: int = DEFAULT_NODE_LIMIT,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    ils_iterations: int = DEFAULT_ILS_ITERATIONS,
    max_ilp_apples: int = DEFAULT_MAX_ILP_APPLES,
    max_lp_apples: int = DEFAULT_MAX_LP_APPLES,
) -> ZoneBound:
    """Lower bound on the zones needed for apples ``xyz`` (n, 3), n >= 1, zone diameter beta."""
    pts = np.asarray(xyz, dtype=np.float64)
    adj = _adjacency(pts, beta_m)
    keep = reduce_dominated(adj)
    sub = adj[keep][:, keep].tocsr()
    best = greedy_mis(sub)
    if len(keep) <= _DENSE_MAX and ils_iterations > 0:
        best = iterated_local_search(sub.toarray() > 0, best, ils_iterations, seed)
    ilp_ran = False
    upper = len(keep)
    if len(best) < upper and len(keep) <= max_lp_apples:
        cliques = _cliques(pts[keep], beta_m)
        upper = int(np.floor(_clique_lp_upper(cliques) + 1e-9))
    proved = len(best) >= upper
    if not proved and len(keep) <= min(max_ilp_apples, max_lp_apples) and node_limit > 0:
        ilp_ran = True
        found, optimal, ilp_upper = _mis_ilp(cliques, node_limit, time_limit_s)
        if found is not None and len(found) > len(best):
            best = found
        upper = min(upper, int(np.floor(ilp_upper + 1e-6)))
        proved = optimal or len(best) >= upper
    witness = np.sort(keep[best])
    _check_witness(pts, witness, beta_m)
    return ZoneBound(
        value=len(witness),
        witness=witness,
        proved=bool(proved),
        mis_upper=max(upper, len(witness)),
        ilp_ran=ilp_ran,
    )


def _check_witness(xyz: np.ndarray, witness: np.ndarray, beta_m: float) -> None:
    """Re-verify that the witness apples are pairwise farther than beta (+ tolerance)."""
    if len(witness) > 1:
        close = cKDTree(xyz[witness]).query_pairs(beta_m + _TOL_M)
        if close:  # pragma: no cover - guarded by construction
            raise AssertionError(f"lower-bound witness has {len(close)} close pairs")
