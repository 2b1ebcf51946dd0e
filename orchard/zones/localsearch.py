"""Local search on a valid zoning: empty zones, and merge t zones into t - 1.

All moves keep every zone's minimum enclosing ball within ``beta/2``:

* empty (1 -> 0): every apple of a zone moves into a neighbouring zone, either
  inside that zone's current ball (cheap test) or with the zone's enclosing
  ball recomputed exactly and still within ``beta/2``;
* merge (t -> t-1, t = 2, 3): of t neighbouring zones, the apples that no other
  zone's current ball holds must fit in t - 1 new balls (one exact enclosing
  ball; or a 2-means split checked exactly); the rest move to zones holding them.

Budgets are counted in enclosing-ball evaluations. Deterministic: zones are
visited smallest first, ties by number.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from scipy.spatial import cKDTree

from orchard.zones.ball import Ball, min_enclosing_ball
from orchard.zones.kmeans import RADIUS_ATOL_M, compact_labels, two_means

DEFAULT_IMPROVE_CHECKS = 4_000  # enclosing-ball evaluations the local search may spend
RECEIVERS_PER_APPLE = 6
MERGE_REACH = 3.0  # zones whose centres are within this many radii are merge partners


class _LiveTree:
    """cKDTree over the live zone centres, answering in zone numbers."""

    def __init__(self, centres: np.ndarray, live: list[int]) -> None:
        self._tree = cKDTree(centres)
        self._live = np.asarray(live, dtype=np.int64)

    def query(self, p: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        k = min(k, len(self._live))
        d, i = self._tree.query(p, k=k)
        return np.atleast_1d(d), self._live[np.atleast_1d(i)]


def _try_empty(
    z: int,
    xyz: np.ndarray,
    members: list[np.ndarray],
    balls: list[Ball | None],
    center_tree: _LiveTree,
    radius: float,
    budget: list[int],
) -> dict[int, list[int]] | None:
    """Receivers for every apple of zone z, or None if some apple fits nowhere."""
    trial: dict[int, tuple[list[int], np.ndarray, float]] = {}
    k = len(members)
    for a in members[z]:
        p = xyz[a]
        found = center_tree.query(p, k=min(k, RECEIVERS_PER_APPLE + 1))[1]
        near = [int(j) for j in found if int(j) != z and balls[int(j)] is not None]
        placed = False
        for j in near:  # cheap test: inside the receiver's current ball of radius beta/2
            ball = balls[j]
            assert ball is not None
            pts, c, r = trial.get(j, (list(members[j]), ball.center, ball.radius_m))
            if np.linalg.norm(p - c) <= radius:
                trial[j] = ([*pts, int(a)], c, max(r, float(np.linalg.norm(p - c))))
                placed = True
                break
        if placed:
            continue
        for j in near:  # exact test: the receiver's enclosing ball with the apple
            ball = balls[j]
            assert ball is not None
            pts, c, r = trial.get(j, (list(members[j]), ball.center, ball.radius_m))
            if np.linalg.norm(p - c) > radius + 2.0 * r:
                continue
            if budget[0] <= 0:
                return None
            budget[0] -= 1
            grown = min_enclosing_ball(xyz[[*pts, int(a)]])
            if grown.radius_m <= radius + RADIUS_ATOL_M:
                trial[j] = ([*pts, int(a)], grown.center, grown.radius_m)
                placed = True
                break
        if not placed:
            return None
    return {j: pts for j, (pts, _, _) in trial.items()}


class _State:
    """Members and enclosing balls of the live zones."""

    def __init__(self, xyz: np.ndarray, labels: np.ndarray, radius: float, checks: int) -> None:
        self.xyz = xyz
        self.radius = radius
        self.budget = [checks]
        k = int(labels.max()) + 1
        self.members = [np.flatnonzero(labels == z) for z in range(k)]
        self.balls: list[Ball | None] = [min_enclosing_ball(xyz[m]) for m in self.members]

    def live(self) -> list[int]:
        return [z for z, b in enumerate(self.balls) if b is not None]

    def tree(self) -> _LiveTree:
        live = self.live()
        return _LiveTree(np.stack([self.balls[z].center for z in live]), live)  # type: ignore[union-attr]

    def set_zone(self, z: int, pts: np.ndarray) -> None:
        if len(pts) == 0:
            self.members[z] = np.zeros(0, dtype=np.int64)
            self.balls[z] = None
        else:
            self.members[z] = np.sort(np.asarray(pts, dtype=np.int64))
            self.balls[z] = min_enclosing_ball(self.xyz[self.members[z]])

    def labels(self) -> np.ndarray:
        out = np.empty(len(self.xyz), dtype=np.int64)
        for z, m in enumerate(self.members):
            out[m] = z
        return compact_labels(out)


def _empty_pass(st: _State) -> bool:
    """Try to empty each zone once (smallest first); True if any vanished."""
    improved = False
    for z in sorted(st.live(), key=lambda z: (len(st.members[z]), z)):
        if st.balls[z] is None or st.budget[0] <= 0:
            continue
        plan = _try_empty(z, st.xyz, st.members, st.balls, st.tree(), st.radius, st.budget)
        if plan is None:
            continue
        for j, pts in plan.items():
            st.set_zone(j, np.asarray(pts))
        st.set_zone(z, np.zeros(0, dtype=np.int64))
        improved = True
    return improved


def _fits(st: _State, pts: np.ndarray) -> bool:
    """Whether the apples fit in one zone; cheap bounds first, exact ball when needed."""
    p = st.xyz[pts]
    if np.max(np.linalg.norm(p - p.mean(axis=0), axis=1)) <= st.radius:
        return True  # a ball of radius beta/2 around the centroid holds them
    far = p[int(np.argmax(np.linalg.norm(p - p[0], axis=1)))]
    if np.max(np.linalg.norm(p - far, axis=1)) > 2.0 * st.radius + 2.0 * RADIUS_ATOL_M:
        return False  # two apples farther apart than beta
    st.budget[0] -= 1
    return min_enclosing_ball(p).radius_m <= st.radius + RADIUS_ATOL_M


def _cover_in(st: _State, rest: np.ndarray, balls: int) -> list[np.ndarray] | None:
    """Split ``rest`` into ``balls`` (1 or 2) groups that each fit, or None."""
    if len(rest) == 0:
        return []
    if balls == 1:
        return [rest] if _fits(st, rest) else None
    if len(rest) == 1:
        return [rest]
    side = two_means(st.xyz[rest])
    a, b = rest[side == 0], rest[side == 1]
    if _fits(st, a) and _fits(st, b):
        return [a, b]
    return None


def _try_merge(st: _State, group: tuple[int, ...]) -> bool:
    """Replace the zones in ``group`` by ``len(group) - 1`` zones if the apples allow."""
    pts = np.concatenate([st.members[z] for z in group])
    others = [z for z in st.live() if z not in group]
    home = np.full(len(pts), -1, dtype=np.int64)
    if others:
        centres = np.stack([st.balls[z].center for z in others])  # type: ignore[union-attr]
        dist, idx = cKDTree(centres).query(st.xyz[pts])
        ok = dist <= st.radius
        home[ok] = np.asarray(others)[idx[ok]]
    rest = pts[home < 0]
    groups = _cover_in(st, rest, len(group) - 1)
    if groups is None:
        return False
    moved: dict[int, list[int]] = {}
    for a, h in zip(pts[home >= 0], home[home >= 0], strict=True):
        moved.setdefault(int(h), []).append(int(a))
    for h, add in moved.items():
        st.set_zone(h, np.concatenate([st.members[h], np.asarray(add, dtype=np.int64)]))
    for pos, z in enumerate(group):
        st.set_zone(z, groups[pos] if pos < len(groups) else np.zeros(0, dtype=np.int64))
    return True


def _merge_pass(st: _State, t: int) -> bool:
    """Try every group of ``t`` mutually close zones once; True if any merge succeeded."""
    live = st.live()
    if len(live) < t:
        return False
    centres = np.stack([st.balls[z].center for z in live])  # type: ignore[union-attr]
    close = cKDTree(centres).query_pairs(MERGE_REACH * st.radius, output_type="ndarray")
    nbr: dict[int, set[int]] = {z: set() for z in live}
    for a, b in close:
        nbr[live[a]].add(live[b])
        nbr[live[b]].add(live[a])
    groups: list[tuple[int, ...]] = []
    for z in live:
        later = sorted(w for w in nbr[z] if w > z)
        for rest in combinations(later, t - 1):
            if t == 3 and rest[1] not in nbr[rest[0]]:
                continue
            groups.append((z, *rest))
    improved = False
    for g in groups:
        if st.budget[0] <= 0:
            break
        if any(st.balls[z] is None for z in g):
            continue
        if _try_merge(st, g):
            improved = True
    return improved


def improve_zones(xyz: np.ndarray, labels: np.ndarray, beta_m: float, checks: int) -> np.ndarray:
    """Empty zones and merge pairs and triples of zones until no move helps or the budget ends."""
    st = _State(np.asarray(xyz, dtype=np.float64), labels, beta_m / 2.0, checks)
    while st.budget[0] > 0:
        if _empty_pass(st):
            continue
        if _merge_pass(st, 2):
            continue
        if not _merge_pass(st, 3):
            break
    return st.labels()


def remove_zones(xyz: np.ndarray, labels: np.ndarray, beta_m: float, checks: int) -> np.ndarray:
    """Only the emptying move, repeated until none applies or the budget ends."""
    st = _State(np.asarray(xyz, dtype=np.float64), labels, beta_m / 2.0, checks)
    while st.budget[0] > 0 and _empty_pass(st):
        pass
    return st.labels()
