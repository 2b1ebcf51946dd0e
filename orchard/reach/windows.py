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
the margins), so any cover's zones that reach window ``w``'s apples come from the
candidates of windows ``w - 1``, ``w`` and ``w + 1``: at least the LP over those for
``w``'s apples. No position reaches apples of two windows a window apart (they are
more than ``beta`` apart), so those zone sets are disjoint over every other window:
the larger of the sums over the odd and over the even windows bounds every cover
from the candidates.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import csr_matrix

from orchard.reach.cover import Coverage, TreeCover, cover_tree, tree_coverage
from orchard.reach.oracle import ReachOracle
from orchard.reach.setops import unique_rows
from orchard.reach.sides import Side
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
            clipped.append(replace(side, lo=s_lo, hi=s_hi))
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
    values = [
        _window_lp(oracle, covs, windows, k, xyz, radius_m, reach_m) for k in range(len(windows))
    ]
    bound = max(sum(values[0::2]), sum(values[1::2]))
    return TreeCover(zones, sorted(lost), float(bound), n_sets)


def _window_lp(
    oracle: ReachOracle,
    covs: list[Coverage],
    windows: list[Window],
    k: int,
    xyz: np.ndarray,
    radius_m: np.ndarray,
    reach_m: float,
) -> float:
    """The LP bound of window ``k``'s apples over the candidates of windows ``k - 1``,
    ``k`` and ``k + 1`` (every candidate that can reach them)."""
    apples = windows[k].apples
    rows = [covs[k].cov]
    for j in (k - 1, k + 1):
        if 0 <= j < len(covs) and len(covs[j].cands):
            rows.append(oracle.reach_matrix(covs[j].cands, xyz[apples], radius_m[apples], reach_m))
    cov = np.vstack(rows)
    cols = np.flatnonzero(cov.any(axis=0))
    cov = cov[:, cols]
    cov = cov[unique_rows(cov)] if len(cols) else cov[:0]
    if cov.shape[0] == 0:
        return 0.0
    return float(lp_bound(csr_matrix(cov.astype(np.float64)), fast=True).value)
