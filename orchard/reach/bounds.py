"""A certified, reach-aware lower bound on the number of zones of one tree.

The shoulder may stand anywhere in the tree's side workspaces (boxes; see
:func:`orchard.reach.candidates.workspace`). Cut the workspaces into cells; a cell
with centre ``p`` and half-diagonal ``eps`` *possibly* covers apple ``a`` unless it is
certain that no point ``q`` of the cell does, which follows from Lipschitz bounds:

* reach: ``|q - a| <= beta/2`` needs ``|p - a| <= beta/2 + eps``;
* shoulder: a sphere of radius ``r_s`` at ``q`` clear of a capsule needs the sphere of
  radius ``r_s - eps`` at ``p`` clear of it;
* approach: the checked sweep from ``q`` (:func:`orchard.reach.approach.approach_ends`)
  moves by at most ``|q - p|`` at every point when the shoulder moves from ``p`` to
  ``q`` (its end point is a 1-Lipschitz function of the shoulder), so a clear sweep of
  radius ``r_arm`` from ``q`` needs a clear sweep of radius ``r_arm - eps`` from ``p``.

Any plan's ``k`` positions lie in ``k`` cells whose *possible* sets contain what the
positions really cover, so they form a cover of size ``k`` in the relaxed matrix, and
the certified LP bound of that matrix (dual scaled to feasibility over all its rows,
:func:`orchard.zones.setcover.lp_bound_generated`) bounds ``k`` from below for every
plan that picks the given apples with shoulders in the workspaces and arm approaches
clear of the capsules. Cells where some pair is possible but not certain are split in
eight, down to ``min_cell_m`` or until ``max_pairs`` cell-apple pairs were examined
(a work budget; stopping early keeps the bound valid, only weaker). Mesh wood is not
used: ignoring wood only enlarges the possible sets, so the bound stays valid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from orchard.collision.capsules import capsule_boxes
from orchard.collision.kernels import segments_clear
from orchard.collision.reach import approach_ends
from orchard.zones.setcover import greedy_cover, lp_bound_generated

START_CELL_M = 0.24
MIN_CELL_M = 0.03
MAX_PAIRS = 3_000_000
_TINY = 1e-9


@dataclass(frozen=True)
class ReachBound:
    value: float  # certified LP bound on the zones of the given apples (0: none)
    cells: int  # cells of the final partition that possibly cover an apple
    pairs: int  # cell-apple pairs examined (the work spent)


def _cells(lo: np.ndarray, hi: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Centres and (equal) sizes of a partition of the box into cells of side <= h."""
    ext = np.maximum(hi - lo, 1e-9)
    n = np.maximum(1, np.ceil(ext / h)).astype(int)
    size = ext / n
    axes = [lo[d] + size[d] * (np.arange(n[d]) + 0.5) for d in range(3)]
    g = np.meshgrid(*axes, indexing="ij")
    centres = np.column_stack([c.ravel() for c in g])
    return centres, np.tile(size, (len(centres), 1))


def _split(centres: np.ndarray, size: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each cell into its eight octants."""
    offs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * 0.25
    c = (centres[:, None, :] + offs[None] * size[:, None, :]).reshape(-1, 3)
    return c, np.repeat(size / 2.0, 8, axis=0)


def reach_bound(
    boxes: list[tuple[np.ndarray, np.ndarray]],
    apples: np.ndarray,
    apple_radius_m: np.ndarray,
    capsules: tuple[np.ndarray, np.ndarray, np.ndarray],
    *,
    reach_m: float,
    shoulder_radius_m: float,
    arm_radius_m: float,
    stop_m: float,
    min_cell_m: float = MIN_CELL_M,
    max_pairs: int = MAX_PAIRS,
) -> ReachBound:
    """The certified bound of the module docstring for picking all of ``apples``."""
    n = len(apples)
    if n == 0:
        return ReachBound(0.0, 0, 0)
    p0, p1, r = (np.ascontiguousarray(np.asarray(a, dtype=np.float64)) for a in capsules)
    p0, p1, r = p0.reshape(-1, 3), p1.reshape(-1, 3), r.reshape(-1)
    lo_c, hi_c = capsule_boxes(p0, p1, r)
    a_tree = cKDTree(apples)
    cells = [_cells(lo, hi, START_CELL_M) for lo, hi in boxes]
    centres = np.vstack([c for c, _ in cells])
    size = np.vstack([s for _, s in cells])
    rows: list[np.ndarray] = []
    pairs = 0
    while len(centres):
        eps = 0.5 * np.linalg.norm(size, axis=1)
        free = segments_clear(centres, centres, shoulder_radius_m - eps - _TINY, p0, p1, r,
                              lo_c, hi_c)  # fmt: skip
        centres, size, eps = centres[free], size[free], eps[free]
        near = cKDTree(centres).sparse_distance_matrix(
            a_tree, reach_m + float(eps.max(initial=0.0)), output_type="ndarray"
        )
        i, j, d = near["i"].astype(np.int64), near["j"].astype(np.int64), near["v"]
        keep = d <= reach_m + eps[i]
        i, j, d = i[keep], j[keep], d[keep]
        pairs += len(i)
        ends = approach_ends(centres[i], apples[j], apple_radius_m[j], stop_m)
        possible = segments_clear(centres[i], ends, arm_radius_m - eps[i] - _TINY, p0, p1, r,
                                  lo_c, hi_c)  # fmt: skip
        sure = (
            (d <= reach_m - eps[i])
            & segments_clear(centres[i], ends, arm_radius_m + eps[i], p0, p1, r, lo_c, hi_c)
            & segments_clear(
                centres[i], centres[i], shoulder_radius_m + eps[i], p0, p1, r, lo_c, hi_c
            )  # fmt: skip
        )
        unsure = np.zeros(len(centres), dtype=bool)
        unsure[i[possible & ~sure]] = True
        last = size.max(initial=0.0) / 2.0 < min_cell_m or pairs >= max_pairs
        settle = ~unsure | last
        cov = np.zeros((len(centres), n), dtype=bool)
        cov[i[possible], j[possible]] = True
        rows.append(cov[settle & cov.any(axis=1)])
        if last:
            break
        centres, size = _split(centres[~settle], size[~settle])
    relaxed = np.vstack(rows) if rows else np.zeros((0, n), dtype=bool)
    if relaxed.shape[0] == 0 or not np.all(relaxed.any(axis=0)):
        # an apple no cell can possibly reach: no plan picks it; nothing to bound
        return ReachBound(0.0, int(relaxed.shape[0]), pairs)
    _, first = np.unique(np.packbits(relaxed, axis=1), axis=0, return_index=True)
    mat = csr_matrix(relaxed[np.sort(first)].astype(np.float64))
    bound = lp_bound_generated(mat, greedy_cover(mat))
    return ReachBound(bound.value, int(mat.shape[0]), pairs)
