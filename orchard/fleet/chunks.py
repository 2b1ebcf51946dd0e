"""Min-max partition of a unit sequence into contiguous chunks, one per robot.

The units are in a fixed order (a serpentine). Chunk ``k`` is the slice
``order[b[k]:b[k+1]]`` and is done by robot ``pi[k]``, which drives from its depot
to one end of the chunk (whichever is cheaper: forward or reversed) and then
through the chunk in order. With prefix sums, the cost of any chunk for any robot
is O(1); for a fixed ``pi`` the least possible maximum cost is found by bisection
on a time ``T`` with a greedy feasibility test (each chunk as long as ``T`` allows).

Why greedy is exact for a fixed ``pi``: drive lengths form a metric, so moving a
chunk's start later never raises its cost (the drive from the depot grows by at
most the stretch of serpentine skipped), and a chunk's cost grows with its end.
By induction the greedy boundaries are never left of those of any solution with
maximum ``<= T``, so greedy covers all units whenever any partition can.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

BISECTION_STEPS = 64
BISECTION_REL_TOL = 1e-7  # stop when the bracket is this narrow (relative)


def _reversed_ends(start: np.ndarray, G: np.ndarray) -> np.ndarray:
    """``start[j, e-1] + G[e-1]``: monotone in ``e`` by the triangle inequality; the
    running maximum only removes rounding noise so that searchsorted is valid."""
    return np.maximum.accumulate(start + G[None, :], axis=1)


@dataclass(frozen=True, eq=False)
class ChunkCosts:
    """Prefix sums of a unit sequence and depot distances, in seconds."""

    n: int
    K: np.ndarray  # (n,) A[s] + B[s]/v: work "before" position s
    G: np.ndarray  # (n,) G[e-1] = A[e] + B[e-1]/v: work up to the end of position e-1
    start: np.ndarray  # (m, n) drive time from depot j to position i
    H: np.ndarray  # (m, n) start[j, e-1] + G[e-1] (reversed chunks), made monotone
    # The same numbers as Python lists, for the greedy test (bisect on a list is
    # several times faster than numpy's searchsorted on one value).
    _lists: tuple[list[float], list[float], list[list[float]], list[list[float]]] = field(
        init=False, repr=False
    )

    def __post_init__(self) -> None:
        lists = (self.K.tolist(), self.G.tolist(), self.start.tolist(), self.H.tolist())
        object.__setattr__(self, "_lists", lists)

    @classmethod
    def build(cls, service_s: np.ndarray, step_s: np.ndarray, start_s: np.ndarray) -> ChunkCosts:
        """``service_s`` per position, ``step_s[i]`` drive time from position i to i+1,
        ``start_s[j, i]`` drive time from depot j to position i."""
        A = np.concatenate([[0.0], np.cumsum(service_s)])
        B = np.concatenate([[0.0], np.cumsum(step_s)])
        n = len(service_s)
        G = A[1:] + B[:n]
        return cls(n=n, K=A[:n] + B[:n], G=G, start=start_s, H=_reversed_ends(start_s, G))

    def delayed(self, delay_s: np.ndarray) -> ChunkCosts:
        """The same costs with robot ``j`` starting ``delay_s[j]`` later (non-empty chunks)."""
        start = self.start + np.asarray(delay_s, dtype=np.float64)[:, None]
        return ChunkCosts(
            n=self.n, K=self.K, G=self.G, start=start, H=_reversed_ends(start, self.G)
        )

    def cost(self, robot: int, s: int, e: int, reversal: bool) -> tuple[float, bool]:
        """Cost of positions ``s..e-1`` for ``robot`` and whether it runs them reversed."""
        if e <= s:
            return 0.0, False
        inner = self.G[e - 1] - self.K[s]
        fwd, rev = self.start[robot, s] + inner, self.start[robot, e - 1] + inner
        return (float(rev), True) if reversal and rev < fwd else (float(fwd), False)

    def cost_matrix(self, bounds: np.ndarray, reversal: bool) -> np.ndarray:
        """``(chunks, robots)`` matrix of chunk costs (empty chunks cost 0)."""
        s, e = bounds[:-1], bounds[1:]
        full = e > s
        first = np.minimum(s, self.n - 1)
        last = np.maximum(e - 1, 0)
        inner = np.where(full, self.G[last] - self.K[first], 0.0)[:, None]
        cost = self.start[:, first].T + inner
        if reversal:
            cost = np.minimum(cost, self.start[:, last].T + inner)
        return np.where(full[:, None], cost, 0.0)

    def greedy(self, pi: np.ndarray, T: float, reversal: bool) -> np.ndarray | None:
        """Chunk boundaries ``(m+1,)`` with every chunk cost ``<= T``, or None."""
        K, G, start, H = self._lists
        n, s = self.n, 0
        bounds = [0]
        for j in pi.tolist():
            if s < n:
                e = bisect_right(G, T - start[j][s] + K[s])
                if reversal:
                    e = max(e, bisect_right(H[j], T + K[s]))
                s = max(s, e)
            bounds.append(s)
        return np.array(bounds, dtype=np.int64) if s == n else None

    def partition(self, pi: np.ndarray, reversal: bool) -> np.ndarray:
        """Boundaries minimising the largest chunk cost for the chunk-to-robot order ``pi``."""
        if self.n == 0:
            return np.zeros(len(pi) + 1, dtype=np.int64)
        whole = float(self.start[pi[0], 0] + self.G[-1] - self.K[0])
        hi = whole * (1.0 + 1e-12) + 1e-9  # robot pi[0] alone, with room for rounding
        lo = 0.0
        best = self.greedy(pi, hi, reversal)
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi or hi - lo <= BISECTION_REL_TOL * hi:
                break
            found = self.greedy(pi, mid, reversal)
            if found is None:
                lo = mid
            else:
                hi, best = mid, found
        assert best is not None
        return best
