"""Tours through all nodes of a cost matrix: the one entry point for HOPP stages 1 and 2.

``solve_tour`` validates its input, answers ``n <= 2`` directly, runs Held-Karp
(:mod:`orchard.tours.exact`, proved optimal) for ``n <= EXACT_MAX_NODES`` and the
iterated local search (:mod:`orchard.tours.heuristic`) above that.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchard.errors import InputError
from orchard.tours.exact import EXACT_MAX_NODES, held_karp_order
from orchard.tours.heuristic import default_effort, heuristic_order


@dataclass(frozen=True, eq=False)
class Tour:
    """A visiting order and its cost.

    ``order``: int64 node indices, every node exactly once. ``length``: sum of the
    costs along ``order`` (plus the return edge when the tour is closed).
    ``proved_optimal``: True when the tour was solved exactly.
    """

    order: np.ndarray
    length: float
    proved_optimal: bool


def solve_tour(
    dist: np.ndarray,
    *,
    start: int | None = None,
    end: int | None = None,
    closed: bool = False,
    seed: int = 0,
    effort: int | None = None,
) -> Tour:
    """Order all nodes of the symmetric cost matrix ``dist`` (n x n, finite, >= 0).

    ``closed=True``: a cycle with ``order[0] == start`` (default 0); ``end`` must be None.
    ``closed=False``: a Hamiltonian path, ``start`` and/or ``end`` fixed when given.
    ``effort``: number of local-search kicks for ``n > EXACT_MAX_NODES`` (ignored below);
    None means ``default_effort(n) = max(50, 2 n)``. The planner's budget is
    ``PlanParams.tour_effort``. CPU per call (see ``docs/tours.md``): well under 1 ms up
    to 30 nodes, a few ms at 100, plus about 0.3 s once per process to load numba.
    The diagonal is ignored. Same input + seed => identical tour.
    """
    d = _validated(dist)
    n = d.shape[0]
    start = _node_index("start", start, n)
    end = _node_index("end", end, n)
    if closed and end is not None:
        raise InputError(f"a closed tour has no separate end, got end={end}")
    if start is not None and start == end and n > 1:
        raise InputError(f"start and end must differ for an open tour of {n} nodes, got {start}")
    if effort is None:
        effort = default_effort(n)
    if isinstance(effort, bool) or not isinstance(effort, int | np.integer) or effort < 0:
        raise InputError(f"effort must be an integer >= 0 or None, got {effort!r}")
    if not isinstance(seed, int | np.integer) or isinstance(seed, bool):
        raise InputError(f"seed must be an integer, got {seed!r}")
    if n <= EXACT_MAX_NODES:
        order = held_karp_order(d, start=start, end=end, closed=closed)
        exact = True
    else:
        order = heuristic_order(
            d, start=start, end=end, closed=closed, seed=int(seed), effort=int(effort)
        )
        exact = False
    return Tour(order=order, length=tour_length(d, order, closed=closed), proved_optimal=exact)


def tour_of_points(
    xyz: np.ndarray,
    *,
    start: int | None = None,
    end: int | None = None,
    closed: bool = False,
    seed: int = 0,
    effort: int | None = None,
) -> Tour:
    """:func:`solve_tour` on the Euclidean distances between the rows of ``xyz`` (n, d)."""
    pts = np.asarray(xyz, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[0] == 0:
        raise InputError(f"xyz must be a non-empty (n, d) array, got shape {pts.shape}")
    if not np.isfinite(pts).all():
        bad = pts[~np.isfinite(pts).all(axis=1)][0]
        raise InputError(f"xyz must be finite, got row {bad.tolist()}")
    dist = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    return solve_tour(dist, start=start, end=end, closed=closed, seed=seed, effort=effort)


def tour_length(dist: np.ndarray, order: np.ndarray, *, closed: bool) -> float:
    """Sum of ``dist`` along ``order`` (plus the return edge when ``closed``)."""
    order = np.asarray(order, dtype=np.int64)
    if order.size < 2:
        return 0.0
    total = float(dist[order[:-1], order[1:]].sum())
    if closed:
        total += float(dist[order[-1], order[0]])
    return total


def _validated(dist: np.ndarray) -> np.ndarray:
    d = np.asarray(dist, dtype=np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1]:
        raise InputError(f"dist must be a square matrix, got shape {d.shape}")
    n = d.shape[0]
    if n == 0:
        raise InputError("dist must hold at least one node, got shape (0, 0)")
    off = ~np.eye(n, dtype=bool)
    vals = d[off]
    if not np.isfinite(vals).all():
        i, j = np.argwhere(~np.isfinite(d) & off)[0]
        raise InputError(f"dist must be finite, got dist[{i}, {j}] = {d[i, j]}")
    if (vals < 0).any():
        i, j = np.argwhere((d < 0) & off)[0]
        raise InputError(f"dist must be >= 0, got dist[{i}, {j}] = {d[i, j]}")
    asym = np.abs(d - d.T) > 1e-9 * np.maximum(np.abs(d), np.abs(d.T)) + 1e-12
    asym &= off
    if asym.any():
        i, j = np.argwhere(asym)[0]
        raise InputError(
            f"dist must be symmetric, got dist[{i}, {j}] = {d[i, j]} != dist[{j}, {i}] = {d[j, i]}"
        )
    d = d.copy()
    np.fill_diagonal(d, 0.0)
    return d


def _node_index(name: str, value: int | None, n: int) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputError(f"{name} must be a node index or None, got {value!r}")
    if not 0 <= int(value) < n:
        raise InputError(f"{name} must be in [0, {n - 1}], got {value}")
    return int(value)
