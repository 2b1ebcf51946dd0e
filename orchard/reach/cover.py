"""Reach-aware zoning of one tree: a set cover over candidate shoulder positions.

A candidate position covers an apple when the apple is within ``beta/2`` of it, the
shoulder sphere there is free of wood, and the arm's straight approach to the apple
is clear (the reach oracle). Candidates of every side's workspace compete for all of
the tree's apples. Distinct coverage sets are kept, minus those contained in a nearby
candidate's set (never needed by a minimum cover, nor by the LP). Then: greedy, the
LP relaxation (certified dual bound), LP rounding, a local search for a cover one set
smaller (:mod:`orchard.reach.search`), and where the LP leaves a gap of one zone the
node-limited HiGHS ILP (a work budget, not wall time, so plans stay deterministic).
Each apple joins the nearest chosen position that covers it; each position is then
moved to the candidate that covers all of its zone's apples with the shortest mean
arm reach (:func:`_improve`). Apples no candidate covers are unreachable. Every
position and approach the zones use is confirmed with FCL afterwards
(:mod:`orchard.reach.confirm`).

The LP value over the candidates is reported as ``candidate_lp_bound``: no cover
*from these candidates* needs fewer zones. It is not a bound over all of space; see
:mod:`orchard.reach.bounds` for a certified one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from orchard.reach.candidates import (
    GRID_SPACING_M,
    REFINE_BELOW,
    REFINE_LEVELS_M,
    base_candidates,
    in_side,
    neighbours,
    refine_candidates,
)
from orchard.reach.oracle import ReachOracle
from orchard.reach.search import shrink_cover
from orchard.reach.setops import drop_near_dominated, packed_rows, unique_rows
from orchard.reach.sides import Side
from orchard.reach.zone_fix import WorkZone
from orchard.zones.setcover import (
    CoverSolution,
    LPBound,
    bool_csr,
    exact_cover,
    greedy_cover,
    lp_bound,
    lp_bound_generated,
    round_cover,
)

NO_POSITION = "no free shoulder position in the side's workspace reaches it with a clear arm"
DEFAULT_NODE_LIMIT = 500  # HiGHS branch-and-bound nodes: the ILP's work budget
ILP_MAX_SETS = 150  # sets left after reduced-cost fixing above which the ILP is skipped
DOMINANCE_M = 0.3  # candidates this close are compared for contained sets
FULL_LP_ROWS = 20_000  # up to this many candidate sets one LP over all of them is fastest
LP_START_ROWS = 300  # largest candidate sets the LP starts from (then row generation)
SEARCH_ROWS = 600  # candidate sets of smallest reduced cost the local search may use
IMPROVE_ROUNDS = 2


@dataclass(frozen=True, eq=False)
class Coverage:
    """Candidates, the side whose workspace holds each, and which of the tree's apples
    each covers (``cov[i, j]``)."""

    cands: np.ndarray  # (m, 3) free candidate positions
    side_of: np.ndarray  # (m,) index of the side the candidate belongs to
    cov: np.ndarray  # (m, n) bool


@dataclass(frozen=True, eq=False)
class TreeCover:
    """The zones of one tree (each with the side it is worked from) and what their
    choice proved."""

    zones: list[tuple[int, WorkZone]]  # (side index, zone)
    unreachable: list[tuple[int, str]]  # (apple index of the tree, reason)
    candidate_lp_bound: float  # certified LP bound over these candidates
    n_candidates: int  # distinct candidate sets


def coverage(
    oracle: ReachOracle, cands: np.ndarray, apples: np.ndarray, radius_m: np.ndarray, reach_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Free candidates that reach at least one apple, and ``cov`` over ``apples``."""
    cands = np.asarray(cands, dtype=np.float64).reshape(-1, 3)
    cands = cands[oracle.free_points(cands)] if len(cands) else cands
    if len(cands) == 0 or len(apples) == 0:
        return cands, np.zeros((len(cands), len(apples)), dtype=bool)
    cov = oracle.reach_matrix(cands, apples, radius_m, reach_m)
    keep = cov.any(axis=1)
    return cands[keep], cov[keep]


def _side_coverage(
    oracle: ReachOracle,
    s: int,
    pts: np.ndarray,
    xyz: np.ndarray,
    radius_m: np.ndarray,
    reach_m: float,
) -> Coverage:
    """Coverage by the free ones of ``pts``, all in side ``s``'s workspace."""
    cands, cov = coverage(oracle, pts, xyz, radius_m, reach_m)
    return Coverage(cands, np.full(len(cands), s, dtype=np.int64), cov)


def _joined(parts: list[Coverage], n: int) -> Coverage:
    if not parts:
        return Coverage(np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros((0, n), bool))
    return Coverage(
        np.vstack([p.cands for p in parts]),
        np.concatenate([p.side_of for p in parts]),
        np.vstack([p.cov for p in parts]),
    )


def _distinct_sets(c: Coverage, cols: np.ndarray) -> np.ndarray:
    """Candidates (ascending) whose sets over the apples ``cols`` are distinct and not
    inside a nearby candidate's set: the rows a minimum cover and the LP need."""
    sets = c.cov[:, cols]
    packed = packed_rows(sets)
    rows = unique_rows(sets, packed)
    keep = drop_near_dominated(c.cands[rows], sets[rows], DOMINANCE_M, packed[rows])
    return rows[keep]


def _lp_support(c: Coverage) -> np.ndarray:
    """Candidates (indices into ``c``) the LP over ``c``'s distinct, undominated sets uses."""
    cols = np.flatnonzero(c.cov.any(axis=0))
    if len(cols) == 0:
        return np.zeros(0, dtype=np.int64)
    rows = _distinct_sets(c, cols)
    bound = lp_bound(bool_csr(c.cov[np.ix_(rows, cols)]), fast=True)
    return rows[bound.x > 1e-9]


def tree_coverage(
    oracle: ReachOracle,
    sides: list[Side],
    xyz: np.ndarray,
    radius_m: np.ndarray,
    reach_m: float,
    spacing_m: float = GRID_SPACING_M,
    levels_m: tuple[float, ...] = REFINE_LEVELS_M,
) -> Coverage:
    """Coverage of the tree's apples by candidates of every side's workspace (an apple
    near the row line may be picked from either aisle): a lattice of ``spacing_m``,
    points around the apples it reaches from fewer than ``REFINE_BELOW`` positions,
    then, for each spacing of ``levels_m``, the 26 lattice neighbours at that spacing of
    the positions the LP over the candidates so far uses (candidates are refined where
    the cover is decided)."""
    n = len(xyz)
    parts = [
        _side_coverage(oracle, s, base_candidates(side, xyz, reach_m, spacing_m), xyz,
                       radius_m, reach_m)
        for s, side in enumerate(sides)
    ]  # fmt: skip
    count = sum((p.cov.sum(axis=0) for p in parts), np.zeros(n, dtype=np.int64))
    hard = np.flatnonzero(count < REFINE_BELOW)
    if len(hard):
        parts += [
            _side_coverage(oracle, s, refine_candidates(side, xyz[hard], reach_m), xyz,
                           radius_m, reach_m)
            for s, side in enumerate(sides)
        ]  # fmt: skip
    c = _joined(parts, n)
    for h in levels_m:
        support = _lp_support(c)
        parts = [c]
        for s, side in enumerate(sides):
            pts = neighbours(c.cands[support[c.side_of[support] == s]], h)
            parts.append(_side_coverage(oracle, s, pts[in_side(side, pts)],
                                        xyz, radius_m, reach_m))  # fmt: skip
        c = _joined(parts, n)
    return c


def _restricted(mat: csr_matrix, bound: LPBound, incumbent: np.ndarray) -> np.ndarray:
    """The rows the local search may use: the incumbent, the LP's support and the
    ``SEARCH_ROWS`` of smallest reduced cost."""
    order = np.lexsort((np.arange(mat.shape[0]), bound.reduced_cost))
    return np.unique(np.r_[incumbent, np.flatnonzero(bound.x > 1e-9), order[:SEARCH_ROWS]])


def cover_tree(
    c: Coverage, xyz: np.ndarray, seed: int, node_limit: int = DEFAULT_NODE_LIMIT
) -> TreeCover:
    """Choose the tree's zones from its coverage (see the module docstring)."""
    reached = c.cov.any(axis=0)
    lost = [(int(j), NO_POSITION) for j in np.flatnonzero(~reached)]
    if not reached.any():
        return TreeCover([], lost, 0.0, 0)
    cols = np.flatnonzero(reached)
    rows = _distinct_sets(c, cols)
    sub = c.cov[np.ix_(rows, cols)]
    mat = bool_csr(sub)
    greedy = greedy_cover(mat)
    if mat.shape[0] <= FULL_LP_ROWS:
        bound = lp_bound(mat, fast=True)
    else:
        largest = np.lexsort((np.arange(len(sub)), -sub.sum(axis=1)))[:LP_START_ROWS]
        bound = lp_bound_generated(mat, np.r_[greedy, largest], fast=True)
    rounded = round_cover(mat, bound.x)
    incumbent = rounded if len(rounded) < len(greedy) else greedy
    floor = int(np.ceil(bound.value - 1e-7))
    pool = _restricted(mat, bound, incumbent)
    local = pool[shrink_cover(sub[pool], np.searchsorted(pool, incumbent), floor, seed)]
    # the ILP only where the LP leaves a gap of one zone: there reduced-cost fixing keeps
    # few sets and the node budget usually settles it; wider gaps it rarely closes
    sol = (
        exact_cover(mat, len(local), bound, node_limit=node_limit, max_ilp_sets=ILP_MAX_SETS)
        if floor >= len(local) - 1
        else CoverSolution(rows=None, optimal=False, ilp_ran=False, ilp_sets=0)
    )
    chosen = local if sol.rows is None else sol.rows
    labels, centres_idx = _improve(c, rows[chosen], cols, xyz)
    zones = []
    for z, row in enumerate(centres_idx):
        members = cols[labels == z]
        if len(members):
            zones.append(
                (int(c.side_of[row]), WorkZone(c.cands[row].copy(), members.astype(np.int64)))
            )
    return TreeCover(zones, lost, float(bound.value), len(rows))


def _assign(
    c: Coverage, centres_idx: np.ndarray, apples: np.ndarray, cols: np.ndarray
) -> np.ndarray:
    """Each apple (of ``cols``) to the nearest chosen position that covers it."""
    cen = c.cands[centres_idx]
    d = np.linalg.norm(cen[:, None, :] - apples[cols][None, :, :], axis=2)
    d[~c.cov[np.ix_(centres_idx, cols)]] = np.inf
    return np.argmin(d, axis=0)


def _improve(
    c: Coverage, centres_idx: np.ndarray, cols: np.ndarray, apples: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Move each zone's position to the candidate covering all its apples with the
    smallest mean distance to them (shorter arm strokes); reassign; repeat."""
    idx = np.array(centres_idx, dtype=np.int64)
    labels = _assign(c, idx, apples, cols)
    for _ in range(IMPROVE_ROUNDS):
        for z in range(len(idx)):
            mine = cols[labels == z]
            if len(mine) == 0:
                continue
            ok = np.flatnonzero(c.cov[:, mine].all(axis=1))
            d = np.linalg.norm(c.cands[ok][:, None, :] - apples[mine][None], axis=2).mean(axis=1)
            idx[z] = ok[int(np.argmin(d))]
        labels = _assign(c, idx, apples, cols)
    return labels, idx
