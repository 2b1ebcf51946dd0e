"""Minimum set cover over a sparse 0/1 matrix (rows = sets, columns = apples).

* ``lp_bound``: the LP relaxation (HiGHS) with a certified dual bound: the
  duals are clipped and scaled until dual feasible, so ``sum(y)`` is a valid
  lower bound on every cover whatever the LP solver's tolerances.
* ``round_cover`` / ``greedy_cover``: covers from the LP solution and the
  classic greedy, both with redundant sets removed.
* ``exact_cover``: proves or improves an incumbent size with the set-cover ILP
  (``scipy.optimize.milp``, node-limited). Sets whose LP reduced cost rules
  them out of any cover smaller than the incumbent are dropped first (exact
  reduced-cost fixing); the ILP asks for a cover with at most ``k - 1`` sets.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import highspy
import numpy as np
from scipy.sparse import csr_matrix, vstack

from orchard.zones.coverage import drop_dominated

DEFAULT_NODE_LIMIT = 2_000
DEFAULT_TIME_LIMIT_S = 60.0  # safety valve only; the node limit is the budget
DEFAULT_MAX_ILP_SETS = 400  # larger reduced problems (after fixing) skip the ILP
_EPS = 1e-7


@dataclass(frozen=True, eq=False)
class LPBound:
    """Certified LP lower bound ``value`` with the LP solution, reduced costs and the
    certified dual ``y`` (one weight per column, no set's weight above 1,
    ``value == y.sum()``)."""

    value: float
    x: np.ndarray
    reduced_cost: np.ndarray
    y: np.ndarray


@dataclass(frozen=True, eq=False)
class CoverSolution:
    """A cover smaller than the incumbent (rows ascending) or None.

    ``optimal``: no cover uses fewer sets than ``rows`` (or than the incumbent
    when ``rows`` is None).
    """

    rows: np.ndarray | None
    optimal: bool
    ilp_ran: bool
    ilp_sets: int  # sets left after reduced-cost fixing


def bool_csr(sets: np.ndarray) -> csr_matrix:
    """The bool matrix ``sets`` (rows = sets, columns = apples) as the float CSR matrix
    the functions here take: the same matrix as ``csr_matrix(sets.astype(float))``
    (indices ascending), built from its nonzeros in about half the time."""
    sets = np.asarray(sets, dtype=bool)
    _, cols = np.nonzero(sets)
    indptr = np.zeros(sets.shape[0] + 1, dtype=np.int32)
    np.cumsum(np.count_nonzero(sets, axis=1), out=indptr[1:])
    return csr_matrix((np.ones(len(cols)), cols.astype(np.int32), indptr), shape=sets.shape)


def _solve_lp(mat: csr_matrix, fast: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Primal ``x`` and (clipped) dual ``y`` of ``min sum x : mat.T x >= 1, x >= 0``.

    ``fast``: HiGHS's dual simplex without presolve, called through ``highspy`` (see
    :func:`_solve_lp_highspy`); it may return another optimal vertex than the default
    (``scipy.optimize.linprog``'s HiGHS), so callers whose results are pinned keep the
    default."""
    if fast:
        return _solve_lp_highspy(mat)
    from scipy.optimize import linprog  # on first use: workers planning trees rarely need it

    m, n = mat.shape
    res = linprog(
        np.ones(m),
        A_ub=-mat.T.tocsr(),
        b_ub=-np.ones(n),
        bounds=(0.0, None),
        method="highs-ds" if fast else "highs",
        options={"presolve": False} if fast else {},
    )
    if res.status != 0 or res.x is None:
        raise ValueError(f"set-cover LP failed: {res.message}")
    return np.asarray(res.x), np.maximum(-np.asarray(res.ineqlin.marginals, dtype=np.float64), 0.0)


def _solve_lp_highspy(mat: csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_solve_lp` by HiGHS's dual simplex, no presolve, the model passed to
    ``highspy`` column-wise (one column per set). On the reach-aware cover's small dense
    LPs (about 150 apples by 1,400 sets) this is 16 % faster than the same solver
    through ``linprog`` (which also validates and converts its input on every call),
    and dual simplex without presolve beats HiGHS's primal simplex, its interior point
    method and presolve (measured, ``docs/zoning.md``)."""
    m, n = mat.shape
    csc = csr_matrix(mat).T.tocsc()  # (n, m): a column per set
    csc.sort_indices()
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("presolve", "off")
    h.setOptionValue("solver", "simplex")
    h.setOptionValue("threads", 1)
    # the model as arrays: filling a HighsLp's matrix from numpy converts it entry by entry
    # (10 % of these LPs' time); every column continuous
    status = h.passModel(
        m, n, csc.nnz, int(highspy.MatrixFormat.kColwise), int(highspy.ObjSense.kMinimize), 0.0,
        np.ones(m), np.zeros(m), np.full(m, highspy.kHighsInf),
        np.ones(n), np.full(n, highspy.kHighsInf),
        csc.indptr.astype(np.int32), csc.indices.astype(np.int32),
        np.asarray(csc.data, dtype=np.float64), np.zeros(m, dtype=np.int32),
    )  # fmt: skip
    if status != highspy.HighsStatus.kOk:
        raise ValueError(f"set-cover LP not accepted by HiGHS: {status}")
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        raise ValueError(f"set-cover LP failed: {h.modelStatusToString(h.getModelStatus())}")
    sol = h.getSolution()
    x = np.maximum(np.asarray(sol.col_value, dtype=np.float64), 0.0)
    return x, np.maximum(np.asarray(sol.row_dual, dtype=np.float64), 0.0)


def _certify(mat: csr_matrix, y: np.ndarray, x: np.ndarray) -> LPBound:
    """Scale ``y`` until no set's load exceeds 1: then ``sum(y)`` bounds every cover."""
    load = np.asarray(mat @ y).ravel()
    peak = float(load.max()) if load.size else 0.0
    if peak > 1.0:
        y = y / peak
        load = load / peak
    return LPBound(value=float(y.sum()), x=x, reduced_cost=1.0 - load, y=y)


def lp_bound(mat: csr_matrix, fast: bool = False) -> LPBound:
    """LP relaxation ``min sum x : mat.T x >= 1, x >= 0`` with a certified dual bound
    (``fast``: see :func:`_solve_lp`)."""
    x, y = _solve_lp(mat, fast)
    return _certify(mat, y, x)


def lp_bound_generated(
    mat: csr_matrix, start: np.ndarray, rounds: int = 5, batch: int = 1500, fast: bool = False
) -> LPBound:
    """:func:`lp_bound` by row generation: solve over ``start`` (which must cover every
    column), add the ``batch`` sets of most negative reduced cost, repeat up to
    ``rounds`` times. The dual is certified over *all* rows of ``mat``, so the bound is
    valid however early the generation stops (and exact when it converges)."""
    m = mat.shape[0]
    active = np.unique(np.asarray(start, dtype=np.int64))
    x_a, y = _solve_lp(mat[active], fast)
    for _ in range(rounds):
        rc = 1.0 - np.asarray(mat @ y).ravel()
        rc[active] = 0.0
        new = np.flatnonzero(rc < -1e-9)
        if len(new) == 0:
            break
        new = new[np.lexsort((new, rc[new]))][:batch]
        active = np.union1d(active, new)
        x_a, y = _solve_lp(mat[active], fast)
    x = np.zeros(m)
    x[active] = x_a
    return _certify(mat, y, x)


def _prune(mat: csr_matrix, rows: list[int]) -> np.ndarray:
    """Drop sets whose every apple is covered by another chosen set (last chosen first)."""
    cover = np.asarray(mat[rows].sum(axis=0)).ravel() if rows else np.zeros(mat.shape[1])
    kept = list(rows)
    for r in reversed(rows):
        cols = mat.indices[mat.indptr[r] : mat.indptr[r + 1]]
        if np.all(cover[cols] > 1):
            cover[cols] -= 1
            kept.remove(r)
    return np.sort(np.asarray(kept, dtype=np.int64))


def greedy_cover(mat: csr_matrix) -> np.ndarray:
    """Greedy: take the set covering most uncovered apples (lowest row on ties), then prune."""
    m = mat.shape[0]
    uncovered = np.ones(mat.shape[1], dtype=bool)
    csc = mat.tocsc()
    gain = np.asarray(mat.sum(axis=1)).ravel()
    chosen: list[int] = []
    while uncovered.any():
        r = int(np.argmax(gain))
        if gain[r] <= 0:
            raise ValueError("set cover infeasible: an apple is in no set")
        chosen.append(r)
        cols = mat.indices[mat.indptr[r] : mat.indptr[r + 1]]
        newly = cols[uncovered[cols]]
        uncovered[newly] = False
        # each set loses one for every newly covered apple it holds (the entries are 1)
        holders = [csc.indices[csc.indptr[j] : csc.indptr[j + 1]] for j in newly.tolist()]
        if holders:
            gain -= np.bincount(np.concatenate(holders), minlength=m)
    return _prune(mat, chosen)


def round_cover(mat: csr_matrix, x: np.ndarray) -> np.ndarray:
    """Take sets by decreasing LP value until all apples are covered, then prune."""
    order = np.lexsort((np.arange(len(x)), -x))
    covered = np.zeros(mat.shape[1], dtype=bool)
    chosen: list[int] = []
    for r in order:
        cols = mat.indices[mat.indptr[r] : mat.indptr[r + 1]]
        if covered[cols].all():
            continue
        chosen.append(int(r))
        covered[cols] = True
        if covered.all():
            break
    if not covered.all():
        raise ValueError("set cover infeasible: an apple is in no set")
    return _prune(mat, chosen)


def exact_cover(
    mat: csr_matrix,
    k: int,
    bound: LPBound,
    node_limit: int = DEFAULT_NODE_LIMIT,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    max_ilp_sets: int = DEFAULT_MAX_ILP_SETS,
) -> CoverSolution:
    """Prove that no cover has fewer than ``k`` sets, or find one with the node-limited ILP."""
    from scipy.optimize import Bounds, LinearConstraint, OptimizeWarning, milp  # first use

    if np.ceil(bound.value - _EPS) >= k:
        return CoverSolution(rows=None, optimal=True, ilp_ran=False, ilp_sets=0)
    target = k - 1
    # any cover with <= target sets uses only sets with reduced cost <= target - bound
    alive = np.flatnonzero(bound.reduced_cost <= target - bound.value + _EPS)
    if len(alive) > 4 * max_ilp_sets or node_limit <= 0:  # hopeless before dominance
        return CoverSolution(rows=None, optimal=False, ilp_ran=False, ilp_sets=len(alive))
    sub, alive = drop_dominated(mat[alive], alive)
    if np.any(np.asarray(sub.sum(axis=0)).ravel() == 0):  # some apple cannot be covered
        return CoverSolution(rows=None, optimal=True, ilp_ran=False, ilp_sets=len(alive))
    if len(alive) > max_ilp_sets or node_limit <= 0:
        return CoverSolution(rows=None, optimal=False, ilp_ran=False, ilp_sets=len(alive))
    m = len(alive)
    rows_a = vstack([sub.T.tocsr(), csr_matrix(np.ones((1, m)))]).tocsr()
    lb = np.r_[np.ones(sub.shape[1]), -np.inf]
    ub = np.r_[np.full(sub.shape[1], np.inf), float(target)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        res = milp(
            c=np.ones(m),
            constraints=LinearConstraint(rows_a, lb=lb, ub=ub),
            integrality=np.ones(m),
            bounds=Bounds(0.0, 1.0),
            options={
                "node_limit": int(node_limit),
                "time_limit": float(time_limit_s),
                "mip_rel_gap": 0.0,
            },
        )
    if res.status == 2:  # infeasible: no cover with fewer sets
        return CoverSolution(rows=None, optimal=True, ilp_ran=True, ilp_sets=m)
    if res.x is not None:
        chosen = np.sort(alive[np.flatnonzero(res.x > 0.5)])
        if np.all(np.asarray(mat[chosen].sum(axis=0)).ravel() >= 1) and len(chosen) < k:
            return CoverSolution(rows=chosen, optimal=res.status == 0, ilp_ran=True, ilp_sets=m)
    return CoverSolution(rows=None, optimal=False, ilp_ran=True, ilp_sets=m)
