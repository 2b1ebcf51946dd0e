"""A long tree (a digitised row given as one tree) covered window by window.

One cover problem over thousands of apples has LPs over tens of thousands of candidate
sets: slow, and a row generation that stops short leaves the search poor reduced
costs. A row is local, though: a shoulder position reaches apples within ``beta / 2``
of it. So a tree whose apples spread more than :data:`LONG_TREE_M` along their longer
horizontal axis is cut into windows of equal width, at least :data:`WINDOW_M` and
more than ``beta`` plus twice the candidates' margin. Each window's apples are
covered from candidates in the workspaces clipped to the window's reach (its apples'
range widened by ``beta / 2`` and :data:`SLACK_M`).

The bound stays one over all the candidates. A candidate of window ``w + 2`` lies
beyond reach of window ``w``'s apples (the window between is wider than ``beta`` plus
the margins), so every candidate that reaches window ``w``'s apples is one of windows
``w - 1``, ``w`` and ``w + 1``. The LP over those for ``w``'s apples gives a dual
weight ``y_j`` per apple of ``w`` with no candidate's weight over ``w``'s apples above
1. Joined over all windows, a candidate's weight (its *load*) is then at most 2, and
above 1 only for candidates reaching apples of two windows. Each apple's weight is
scaled by ``1 / load`` of the most loaded candidate that covers it (1 when none is
above 1): every candidate's scaled weight is then at most its load divided by its
load, so the scaled weights are a feasible dual of the whole tree's LP over all the
candidates and their sum bounds every cover from them (:func:`joined_bound`). Only
apples near the windows' borders lose weight. The larger of the sums over the odd
and over the even windows is also a bound (zone sets reaching windows a window apart
are disjoint) and is kept where it is the larger.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import csr_matrix

from orchard.reach.cover import Coverage, TreeCover, cover_tree, tree_coverage
from orchard.reach.oracle import ReachOracle
from orchard.reach.setops import unique_rows
from orchard.reach.sides import Side, fit_box_z
from orchard.reach.zone_fix import WorkZone
from orchard.zones.setcover import lp_bound

LONG_TREE_M = 12.0  # apples spread wider than this along the tree's long axis: windows
WINDOW_M = 6.0  # the narrowest window
SLACK_M = 0.05  # candidates up to this much beyond a window's reach


@dataclass(frozen=True, eq=False)
class Window:
    """The apples of one window (indices into the tree) and its clipped sides."""

    apples: np.ndarray
    sides: list[Side]


def split(xyz: np.ndarray, sides: list[Side], beta_m: float) -> list[Window] | None:
    """The windows of a long tree, or None when the tree is not long."""
    if len(xyz) == 0:
        return None
    extent = xyz[:, :2].max(axis=0) - xyz[:, :2].min(axis=0)
    axis = int(np.argmax(extent))
    width = max(WINDOW_M, beta_m + 4 * SLACK_M)
    if extent[axis] <= max(LONG_TREE_M, 2 * width):
        return None
    n = int(extent[axis] // width)
    lo = float(xyz[:, axis].min())
    step = float(extent[axis]) / n
    which = np.clip(np.floor((xyz[:, axis] - lo) / step).astype(np.int64), 0, n - 1)
    out = []
    reach = beta_m / 2.0 + SLACK_M
    for w in range(n):
        apples = np.flatnonzero(which == w)
        if len(apples) == 0:
            continue
        a0, a1 = float(xyz[apples, axis].min()) - reach, float(xyz[apples, axis].max()) + reach
        clipped = []
        for side in sides:
            s_lo, s_hi = side.lo.astype(np.float64).copy(), side.hi.astype(np.float64).copy()
            s_lo[axis], s_hi[axis] = max(s_lo[axis], a0), min(s_hi[axis], a1)
            clipped.append(fit_box_z(replace(side, lo=s_lo, hi=s_hi)))
        out.append(Window(apples, clipped))
    return out


def cover_windows(
    oracle: ReachOracle,
    windows: list[Window],
    xyz: np.ndarray,
    radius_m: np.ndarray,
    reach_m: float,
    seed: int,
) -> TreeCover:
    """Each window covered from its own candidates; the bound over all of them (see the
    module docstring). Zones and unreachable apples come back in the tree's indices."""
    covs: list[Coverage] = []
    zones: list[tuple[int, WorkZone]] = []
    lost: list[tuple[int, str]] = []
    n_sets = 0
    for k, win in enumerate(windows):
        c = tree_coverage(oracle, win.sides, xyz[win.apples], radius_m[win.apples], reach_m)
        got = cover_tree(c, xyz[win.apples], seed + k)
        covs.append(c)
        zones += [(s, WorkZone(z.center, win.apples[z.apples])) for s, z in got.zones]
        lost += [(int(win.apples[j]), why) for j, why in got.unreachable]
        n_sets += got.n_candidates
    offsets = np.cumsum([0] + [len(c.cands) for c in covs])  # candidates' global indices
    parts = [
        _window_lp(oracle, covs, offsets, windows, k, xyz, radius_m, reach_m)
        for k in range(len(windows))
    ]
    values = [float(y.sum()) for _, _, y in parts]
    joined = joined_bound(parts, int(offsets[-1]))
    bound = max(sum(values[0::2]), sum(values[1::2]), joined)
    return TreeCover(zones, sorted(lost), float(bound), n_sets)


def joined_weights(
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]], n_candidates: int
) -> list[np.ndarray]:
    """Dual weights of the whole tree's cover LP from the windows' duals.

    ``parts``: per window, the global index of each candidate that reaches its apples
    (``(m,)``), their coverage of its apples (``(m, n)`` bool) and the window's
    certified dual weights of those apples (``(n,)``: no candidate's weight above 1).
    Each candidate's load is its weight summed over the windows; each apple's weight is
    divided by the largest load (at least 1) among the candidates covering it, so no
    candidate's weight over all the apples exceeds 1 (see the module docstring). Returns
    the scaled weights, per window."""
    load = np.zeros(n_candidates)
    for cand, cov, y in parts:
        np.add.at(load, cand, cov.astype(np.float64) @ y)
    out = []
    for cand, cov, y in parts:
        worst = np.where(cov, np.maximum(load[cand], 1.0)[:, None], 1.0).max(axis=0, initial=1.0)
        out.append(y / worst)
    return out


def joined_bound(
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]], n_candidates: int
) -> float:
    """The sum of :func:`joined_weights`: a bound on every cover from the candidates."""
    return float(sum(w.sum() for w in joined_weights(parts, n_candidates)))


def _window_lp(
    oracle: ReachOracle,
    covs: list[Coverage],
    offsets: np.ndarray,
    windows: list[Window],
    k: int,
    xyz: np.ndarray,
    radius_m: np.ndarray,
    reach_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The LP of window ``k``'s apples over the candidates of windows ``k - 1``, ``k``
    and ``k + 1`` (every candidate that can reach them): ``(the candidates' global
    indices, window ``j``'s starting at ``offsets[j]``; their coverage of the apples;
    the certified dual weight of each apple)``. Its value is the weights' sum."""
    apples = windows[k].apples
    index, rows = [], []
    for j in (k, k - 1, k + 1):
        if not (0 <= j < len(covs)) or len(covs[j].cands) == 0:
            continue
        cov_j = (
            covs[k].cov
            if j == k
            else oracle.reach_matrix(covs[j].cands, xyz[apples], radius_m[apples], reach_m)
        )
        index.append(offsets[j] + np.arange(len(cov_j), dtype=np.int64))
        rows.append(cov_j)
    if not rows:
        return np.zeros(0, dtype=np.int64), np.zeros((0, len(apples)), bool), np.zeros(len(apples))
    cov = np.vstack(rows)
    y = np.zeros(len(apples))
    cols = np.flatnonzero(cov.any(axis=0))
    if len(cols):
        sub = cov[:, cols]
        distinct = sub[unique_rows(sub)]
        y[cols] = lp_bound(csr_matrix(distinct.astype(np.float64)), fast=True).y
    return np.concatenate(index), cov, y
