"""The obstacle mesh as pieces with boxes: each query asks only the wood that can matter.

The obstacle file of a plan folder lists its per-tree pieces in its header
(:mod:`orchard.obstacle_file`); a file without them, or a mesh in memory, is one
piece. The validator surveys the pieces once (:func:`survey_file`: each one's bounding
box, whether it is closed, its orientation; and that its faces stay inside it) and then
answers each query from the pieces its box allows, loading them on demand
(:class:`WoodQueries`). Only geometry decides which pieces are asked, never which tree
a move belongs to, and the answers are exactly those of the whole mesh:

- a swept sphere touches the mesh when it touches a piece; a piece whose box lies
  farther than the radius from the segment's box cannot be touched;
- the distance from a segment to the mesh is the smallest over the pieces; pieces are
  asked nearest box first, and one whose box lies farther than the best distance so
  far (plus ``SLACK_M``) cannot be nearer;
- a point's ray crossings add over pieces (:mod:`orchard.validate.crossings`); a piece
  whose box is not above the point has none.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from orchard.obstacle_file import ObstacleLayout, read_layout
from orchard.validate.crossings import RAY_SHIFT_XY, closed_and_consistent, is_inside, volume6
from orchard.validate.sweep import DISTANCE_CAP_M, MeshSweeper

SLACK_M = 1e-6  # box tests reach this much farther: more pieces asked, never fewer
NEAR_M = 1.0  # the distance search first asks the pieces whose boxes lie this near
MAX_CACHED = 16  # pieces kept built (grids, FCL model, crossings) per WoodQueries, least recent out
PAIR_BLOCK = 1024  # queries whose box gaps to the pieces are taken at once


@dataclass(frozen=True, eq=False)
class WoodIndex:
    """What a query needs to know of the wood: per piece its box (``lo``, ``hi``:
    ``(p, 3)``; ``+inf``/``-inf`` for a piece without faces), and of the whole mesh
    whether it is closed (watertight, consistently wound) and its orientation (+1: the
    normals point out). The pieces are read from ``layout`` or are the one in-memory
    mesh ``mesh``."""

    lo: np.ndarray
    hi: np.ndarray
    closed: bool
    orientation: float
    layout: ObstacleLayout | None = None
    mesh: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def n_pieces(self) -> int:
        return len(self.lo)


def _box(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box of a piece's vertices (of all of them: a larger box only asks more)."""
    if len(faces) == 0:
        return np.full(3, np.inf), np.full(3, -np.inf)
    return vertices.min(axis=0), vertices.max(axis=0)


def _index(
    boxes: list[tuple[np.ndarray, np.ndarray]],
    closed: list[bool],
    volume: float,
    layout: ObstacleLayout | None = None,
    mesh: tuple[np.ndarray, np.ndarray] | None = None,
) -> WoodIndex:
    """``closed``: one flag per piece with faces (the mesh is closed when all are)."""
    lo = np.array([b[0] for b in boxes], dtype=np.float64).reshape(-1, 3)
    hi = np.array([b[1] for b in boxes], dtype=np.float64).reshape(-1, 3)
    orientation = 1.0 if volume >= 0.0 else -1.0
    return WoodIndex(lo, hi, bool(closed) and all(closed), orientation, layout, mesh)


def survey_mesh(vertices: np.ndarray, faces: np.ndarray) -> WoodIndex:
    """One in-memory mesh as one piece."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    closed = [closed_and_consistent(f)] if len(f) else []
    return _index([_box(v, f)], closed, volume6(v, f), mesh=(v, f))


def survey_file(path: str | Path, *, pieces: bool = True) -> WoodIndex | None:
    """The pieces of an obstacle file of orchard's PLY layout (read one at a time), or
    None for a file of any other kind. ``pieces=False`` takes the file as one piece
    whatever its header says (the whole-file check)."""
    layout = read_layout(path)
    if layout is None:
        return None
    if not pieces:
        layout = layout.whole()
    boxes, closed, volume = [], [], 0.0
    with layout.open() as handle:
        for k in range(layout.n_pieces):
            v, f = layout.read_piece(k, handle)
            boxes.append(_box(v, f))
            if len(f):  # a piece without faces adds nothing to the mesh
                closed.append(closed_and_consistent(f))
                volume += volume6(v, f)
    return _index(boxes, closed, volume, layout=layout)


def _box_gaps(lo: np.ndarray, hi: np.ndarray, qlo: np.ndarray, qhi: np.ndarray) -> np.ndarray:
    """Distance from the box ``qlo..qhi`` to each box ``lo[k]..hi[k]``."""
    gap = np.maximum(np.maximum(lo - qhi, qlo - hi), 0.0)
    return np.sqrt((gap * gap).sum(axis=1))


class WoodQueries:
    """Answers queries against a :class:`WoodIndex`, building the pieces it needs (at
    most ``MAX_CACHED`` at once). ``within``: a box ``(lo, hi)`` holding every query to
    come and ``reach_m`` at least their largest radius; the pieces farther from it are
    left out of the box tests except when a distance search gets that far. ``grow_m``:
    the radius each piece's grid is filed for (:class:`~orchard.validate.sweep.MeshSweeper`);
    distances below it come from the grids. Use as a context manager: it holds the file
    open."""

    def __init__(
        self,
        index: WoodIndex,
        within: tuple[np.ndarray, np.ndarray] | None = None,
        reach_m: float = 0.0,
        grow_m: float = DISTANCE_CAP_M,
    ) -> None:
        self.index = index
        self.grow_m = float(grow_m)
        self._cache: OrderedDict[int, MeshSweeper] = OrderedDict()
        self._handle: BinaryIO | None = None
        self._live = np.flatnonzero(np.isfinite(index.lo[:, 0]))
        self._near = self._live
        self._reach_m = math.inf
        if within is not None:
            gap = _box_gaps(index.lo[self._live], index.hi[self._live], *within)
            self._reach_m = max(float(reach_m), NEAR_M) + SLACK_M
            self._near = self._live[gap <= self._reach_m]
        self._lo, self._hi = index.lo[self._near], index.hi[self._near]

    def __enter__(self) -> WoodQueries:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    def _piece(self, k: int) -> MeshSweeper:
        sweeper = self._cache.get(k)
        if sweeper is not None:
            self._cache.move_to_end(k)
            return sweeper
        if self.index.mesh is not None:
            sweeper = MeshSweeper(*self.index.mesh, self.grow_m)
        else:
            layout = self.index.layout
            assert layout is not None
            if self._handle is None:
                self._handle = layout.open()
            sweeper = MeshSweeper(*layout.read_piece(k, self._handle), self.grow_m)
        self._cache[k] = sweeper
        if len(self._cache) > MAX_CACHED:
            self._cache.popitem(last=False)
        return sweeper

    def hits(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool:
        """A sphere of ``radius_m`` swept from ``a`` to ``b`` touches the wood."""
        if radius_m + SLACK_M > self._reach_m:
            raise ValueError(f"radius {radius_m} m beyond the reach {self._reach_m} m")
        gap = _box_gaps(self._lo, self._hi, np.minimum(a, b), np.maximum(a, b))
        return any(
            self._piece(int(k)).segment_hits(a, b, radius_m)
            for k in self._near[gap <= radius_m + SLACK_M]
        )

    def _pairs(
        self, a: np.ndarray, b: np.ndarray, reach_m: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(query, piece)`` pairs, piece-major, where the box of segment ``a[q] -> b[q]``
        lies within ``reach_m[q]`` (plus ``SLACK_M``) of the piece's box (pieces are
        indices into the index)."""
        qs, ps = [], []
        for s in range(0, len(a), PAIR_BLOCK):
            qlo = np.minimum(a[s : s + PAIR_BLOCK], b[s : s + PAIR_BLOCK])
            qhi = np.maximum(a[s : s + PAIR_BLOCK], b[s : s + PAIR_BLOCK])
            gap2 = np.zeros((len(qlo), len(self._lo)))
            for d in range(3):  # (a sum over a short last axis is slow in numpy)
                g = np.maximum(
                    np.maximum(
                        self._lo[None, :, d] - qhi[:, None, d],
                        qlo[:, None, d] - self._hi[None, :, d],
                    ),
                    0.0,
                )
                gap2 += g * g
            near = np.sqrt(gap2) <= (reach_m[s : s + PAIR_BLOCK] + SLACK_M)[:, None]
            q, k = np.nonzero(near)
            qs.append(q + s)
            ps.append(self._near[k])
        q = np.concatenate(qs) if qs else np.zeros(0, dtype=np.int64)
        k = np.concatenate(ps) if ps else np.zeros(0, dtype=np.int64)
        order = np.lexsort((q, k))
        return q[order], k[order]

    def sweeps(
        self,
        hit_a: np.ndarray,
        hit_b: np.ndarray,
        hit_r: np.ndarray,
        dist_a: np.ndarray,
        dist_b: np.ndarray,
        dist_cap_m: float = math.inf,
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`hits` of every ``hit_a[i] -> hit_b[i]`` of radius ``hit_r[i]`` and
        :meth:`distance` of every ``dist_a[j] -> dist_b[j]``, the same answers one by one,
        asked piece by piece: every piece a query's box allows answers all of its
        queries at once (a distance from the grids where some piece has wood within
        their cap of the segment, which is then the least; else one by one).
        ``dist_cap_m``: distances of at least this are answered ``inf``, unmeasured (it
        must not exceed ``grow_m``): the pieces asked are only those within it."""
        hit_r = np.asarray(hit_r, dtype=np.float64)
        if np.any(hit_r + SLACK_M > self._reach_m):
            raise ValueError(f"radius {hit_r.max()} m beyond the reach {self._reach_m} m")
        capped = math.isfinite(dist_cap_m)
        if capped and dist_cap_m > self.grow_m:
            raise ValueError(f"distance cap {dist_cap_m} m beyond the grids' {self.grow_m} m")
        hits = np.zeros(len(hit_a), dtype=bool)
        dists = np.full(len(dist_a), math.inf)
        hq, hk = self._pairs(hit_a, hit_b, hit_r)
        reach = dist_cap_m if capped else min(self.grow_m, DISTANCE_CAP_M)
        dq, dk = self._pairs(dist_a, dist_b, np.full(len(dist_a), reach))
        for k in np.union1d(hk, dk).tolist():  # (the pairs are sorted by piece)
            piece = self._piece(int(k))
            mine = hq[np.searchsorted(hk, k) : np.searchsorted(hk, k, side="right")]
            for r in np.unique(hit_r[mine]).tolist():
                some = mine[hit_r[mine] == r]
                hits[some] |= piece.hits_many(hit_a[some], hit_b[some], r)
            mine = dq[np.searchsorted(dk, k) : np.searchsorted(dk, k, side="right")]
            if len(mine):
                dists[mine] = np.minimum(
                    dists[mine], piece.distances_below_cap(dist_a[mine], dist_b[mine])
                )
        dists[dists >= reach] = math.inf  # measured only below it (a farther piece may be nearer)
        if capped:
            return hits, dists
        for j in np.flatnonzero(dists == math.inf).tolist():
            dists[j] = self.distance(dist_a[j], dist_b[j])
        return hits, dists

    def _nearest(
        self, a: np.ndarray, b: np.ndarray, ks: np.ndarray, gap: np.ndarray, best: float
    ) -> float:
        """``best`` lowered by the pieces ``ks`` (box gaps ``gap``), nearest box first."""
        for j in np.argsort(gap, kind="stable"):
            if gap[j] > best + SLACK_M or best <= 0.0:
                break
            best = min(best, self._piece(int(ks[j])).segment_distance(a, b, best))
        return best

    def distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """Distance from the segment ``a -> b`` to the wood (0 when it crosses it, inf
        without wood)."""
        qlo, qhi = np.minimum(a, b), np.maximum(a, b)
        gap = _box_gaps(self._lo, self._hi, qlo, qhi)
        near = gap <= NEAR_M
        best = self._nearest(a, b, self._near[near], gap[near], math.inf)
        if best + SLACK_M > NEAR_M:  # a piece beyond NEAR_M may still be nearer
            gap = _box_gaps(self.index.lo[self._live], self.index.hi[self._live], qlo, qhi)
            far = gap > NEAR_M
            best = self._nearest(a, b, self._live[far], gap[far], best)
        return best

    def inside(self, xyz: np.ndarray) -> bool:
        """``xyz`` lies inside the wood (the whole mesh's ray-crossing rule)."""
        p = np.asarray(xyz, dtype=np.float64)
        xy = p[:2] + RAY_SHIFT_XY
        lo, hi = self._lo, self._hi
        above = (
            (lo[:, 0] <= xy[0] + SLACK_M)
            & (hi[:, 0] >= xy[0] - SLACK_M)
            & (lo[:, 1] <= xy[1] + SLACK_M)
            & (hi[:, 1] >= xy[1] - SLACK_M)
            & (hi[:, 2] >= p[2] - SLACK_M)
        )
        signed = count = 0
        for k in self._near[above]:
            s, c = self._piece(int(k)).crossings(p)
            signed, count = signed + s, count + c
        return is_inside(signed, count, self.index.closed, self.index.orientation)
