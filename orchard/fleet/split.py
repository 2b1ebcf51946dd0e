"""Min-makespan split of work units over a fleet of robots with their own depots.

Hierarchical and fast (2,000 units in about a second on one core):

1. Order all units along a serpentine: aisle by aisle, alternating direction
   (four variants: aisles south-north or north-south, first aisle west-east or
   east-west). On the aisle network a serpentine is the natural single-robot
   tour; windowed 2-opt found nothing to improve on it in our benchmarks.
2. Cut the serpentine into one contiguous chunk per robot, minimising the
   largest chunk cost (drive from the robot's depot to its chunk's first unit,
   drives inside the chunk, service) exactly for a given chunk-to-robot order, by
   bisection over prefix sums (:mod:`orchard.fleet.chunks`). A chunk may also be
   run backwards when the robot's depot is nearer its far end ("reversal").
3. Re-assign chunks to robots by a bottleneck assignment
   (``scipy.optimize.linear_sum_assignment`` on thresholded costs) and cut again
   for the new order, while the makespan drops. Start orders: robots sorted by
   where their depot meets the serpentine, plus (for the serpentines, whose chunks
   may fall anywhere) ``restarts`` random orders drawn from ``seed``.
4. Insert safety waits (:mod:`orchard.fleet.schedule`) into the distinct
   candidates in order of their makespan without waits (the best row-block
   candidate first: it has few waits, so its makespan is a good bar), skipping
   those whose makespan without waits cannot beat the best found (waits only
   add) and giving a schedule up as soon as one robot cannot beat it. For the
   best few, feed each robot's waits back into step 2 as a late start (so work
   moves away from robots that must wait).
5. Reorder units locally around the remaining waits of the critical robot
   (:func:`orchard.fleet.waits.repair_waits`) while the makespan drops; robots
   that finish early take over the last units of the slowest
   (:func:`orchard.fleet.waits.steal_tails`); reorder again; then move single
   units of the slowest robot into other robots' routes at any position
   (:func:`orchard.fleet.waits.relocate_units`, a budget of schedules that shrinks
   with the number of units).

Contiguous chunks keep robots in different stretches of the orchard; what is
left are crossings of two robots in neighbouring aisles (both sides of one
tree), which cost at most about one unit's service time each.

Robots end where their last unit is: no return to the depot is planned or timed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from orchard.errors import InputError
from orchard.fleet.bounds import makespan_lower_bound
from orchard.fleet.chunks import ChunkCosts
from orchard.fleet.layout import AisleLayout, AislePoint, point_arrays, ready_times
from orchard.fleet.schedule import (
    RouteMemo,
    check_speed,
    conflict_neighbours,
    timelines_of,
    unconstrained_finish,
)
from orchard.fleet.timeline import Timeline
from orchard.fleet.travel import drive_lengths
from orchard.fleet.waits import (
    RELOCATE_MAX_EVALUATIONS,
    RELOCATE_UNIT_EVALUATIONS,
    Routes,
    Scheduled,
    relocate_units,
    repair_waits,
    schedule_with_promotion,
    steal_tails,
)
from orchard.fleet.work import UnitArrays, WorkUnit

__all__ = ["FleetPlan", "WorkUnit", "split_work"]

MAX_ROUNDS = 20  # cut / re-assign rounds
FEEDBACK_CANDIDATES = 3  # best candidates whose waits are fed back
FEEDBACK_ROUNDS = 3


@dataclass(frozen=True, eq=False)
class FleetPlan:
    """Routes per robot (unit indices in order) and their safety-checked timelines."""

    routes: Routes
    finish_s: np.ndarray  # per robot, including safety waits
    makespan_s: float
    lower_bound_s: float
    efficiency: float  # lower_bound_s / makespan_s (1.0 when there is no work)
    timelines: tuple[Timeline, ...]


def serpentine(units: UnitArrays, north_first: bool, east_first: bool) -> np.ndarray:
    """Unit indices aisle by aisle, alternating direction over the non-empty aisles."""
    aisles = np.unique(units.aisle)
    if north_first:
        aisles = aisles[::-1]
    rank = np.empty(int(units.aisle.max()) + 1, dtype=np.int64)
    rank[aisles] = np.arange(len(aisles))
    r = rank[units.aisle]
    direction = np.where((r % 2 == 0) != east_first, 1.0, -1.0)
    return np.lexsort((np.arange(len(units)), direction * units.x_m, r))


def unit_rows(units: UnitArrays, layout: AisleLayout) -> np.ndarray:
    """The tree row of each unit: the row north of its aisle when its shoulder points
    lie north of the aisle line on average, else the row south of it (units without
    shoulder points: north, as far as there is a row)."""
    y = layout.aisle_y(units.aisle)
    total = np.zeros(len(units))
    count = np.zeros(len(units))
    np.add.at(total, units.shoulder_owner, units.shoulder_xy[:, 1])
    np.add.at(count, units.shoulder_owner, 1.0)
    mean = np.where(count > 0, total / np.maximum(count, 1.0), np.inf)
    row = np.where(mean >= y, units.aisle, units.aisle - 1)
    return np.clip(row, 0, layout.n_rows - 1).astype(np.int64)


def row_blocks(
    units: UnitArrays,
    rows: np.ndarray,
    blocks_per_row: int,
    back: tuple[bool, bool] = (True, True),
    mirror_odd_rows: bool = False,
    stagger: bool = False,
) -> np.ndarray:
    """Unit indices block by block: each row's trees cut into ``blocks_per_row`` runs of
    about equal work (west to east); in each block the south side west to east, then
    the north side east to west (``back[0]`` for even blocks, ``back[1]`` for odd
    ones) or again west to east; rows south to north. ``mirror_odd_rows``: rows
    1, 3, ... run east to west instead (blocks and sides), so that where a row's
    robots leave the aisle it shares with the next row, that row's robots arrive
    at the other end of their blocks. ``stagger``: odd blocks start with the north
    side, so that neighbouring blocks' robots work opposite aisles of the row.

    Chunks of this order give each robot whole stretches of trees, both sides, so
    robots in one row keep a block apart and robots of neighbouring rows work the
    aisle they share at different times (every row starts with its south side)."""
    out = []
    for r in np.unique(rows):
        mine = np.flatnonzero(rows == r)
        trees, tree_of = np.unique(units.tree_code[mine], return_inverse=True)
        flip = -1.0 if mirror_odd_rows and r % 2 == 1 else 1.0
        x = flip * units.x_m[mine]
        tx = np.bincount(tree_of, weights=x) / np.bincount(tree_of)
        rank = np.lexsort((trees, tx))  # tree positions, west to east
        work = np.bincount(tree_of, weights=units.service_s[mine])[rank]
        cum = np.cumsum(work) - 0.5 * work
        total = float(work.sum()) or 1.0
        block_of_tree = np.empty(len(trees), dtype=np.int64)
        block_of_tree[rank] = np.minimum(
            (cum / total * blocks_per_row).astype(np.int64), blocks_per_row - 1
        )
        b = block_of_tree[tree_of]
        north = units.aisle[mine] > r  # the row's north side is aisle r + 1
        turn = np.where(b % 2 == 0, back[0], back[1])
        key_x = np.where(north & turn, -x, x)
        first = np.where(stagger & (b % 2 == 1), ~north, north)
        out.append(mine[np.lexsort((mine, key_x, first, b))])
    return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)


def bottleneck_assignment(cost: np.ndarray) -> np.ndarray:
    """Robot per chunk minimising the largest cost, then the sum among those."""
    values = np.unique(cost)
    lo, hi = 0, len(values) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        rows, cols = linear_sum_assignment(cost > values[mid])
        if (cost[rows, cols] > values[mid]).any():
            lo = mid + 1
        else:
            hi = mid
    penalty = float(cost.sum()) + 1.0
    rows, cols = linear_sum_assignment(np.where(cost > values[lo], penalty, cost))
    return cols[np.argsort(rows)]


def _chunking(costs: ChunkCosts, pi: np.ndarray, reversal: bool) -> tuple[np.ndarray, np.ndarray]:
    """Alternate exact cuts and bottleneck re-assignment while the makespan drops.

    Returns chunk boundaries and the robot of each chunk."""
    best_span, best = np.inf, None
    for _ in range(MAX_ROUNDS):
        bounds = costs.partition(pi, reversal)
        cost = costs.cost_matrix(bounds, reversal)
        pi_new = bottleneck_assignment(cost)
        span = float(cost[np.arange(len(pi)), pi_new].max())
        if best is not None and not span < best_span * (1.0 - 1e-12):
            break
        best_span, best, pi = span, (bounds, pi_new), pi_new
    assert best is not None
    return best


@dataclass(frozen=True, eq=False)
class _Setup:
    """One serpentine with its chunk costs, a start order and the reversal setting."""

    order: np.ndarray
    costs: ChunkCosts
    pi0: np.ndarray
    reversal: bool
    blocks: bool  # a row-block order (few waits by design): scheduled first

    def routes(self, delay_s: np.ndarray | None = None) -> Routes:
        """Chunk routes per robot; ``delay_s[j]``: robot ``j`` counted as starting later."""
        costs = self.costs if delay_s is None else self.costs.delayed(delay_s)
        bounds, pi = _chunking(costs, self.pi0, self.reversal)
        routes: list[tuple[int, ...]] = [() for _ in range(costs.start.shape[0])]
        for k, j in enumerate(pi):
            s, e = int(bounds[k]), int(bounds[k + 1])
            chunk = self.order[s:e]
            if costs.cost(int(j), s, e, self.reversal)[1]:
                chunk = chunk[::-1]
            routes[int(j)] = tuple(chunk.tolist())
        return tuple(routes)


def _setups(
    units: UnitArrays,
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    v: float,
    rng: np.random.Generator,
    restarts: int,
) -> list[_Setup]:
    m = len(depots)
    d_aisle, d_x = point_arrays(depots)
    random_orders = [rng.permutation(m) for _ in range(restarts)]
    rows = unit_rows(units, layout)
    n_rows = len(np.unique(rows))
    orders = [
        serpentine(units, north_first, east_first)
        for north_first in (False, True)
        for east_first in (False, True)
    ]
    n_serpentines = len(orders)
    per_row = -(-m // n_rows)
    for k in sorted({max(1, m // n_rows), max(1, per_row - 1), per_row, 2 * per_row}):
        for mirror in (False, True):
            for back in ((True, True), (False, False), (True, False), (False, True)):
                orders.append(row_blocks(units, rows, k, back, mirror))
            orders.append(row_blocks(units, rows, k, (True, True), mirror, stagger=True))
    out = []
    for k, order in enumerate(orders):
        a, x, f = units.aisle[order], units.x_m[order], units.face[order]
        step_s = drive_lengths(layout, a[:-1], x[:-1], a[1:], x[1:], f[:-1], f[1:]) / v
        start_s = drive_lengths(layout, d_aisle[:, None], d_x[:, None], a, x) / v
        start_s = start_s + ready_times(depots)[:, None]
        costs = ChunkCosts.build(units.service_s[order], step_s, start_s)
        meet = np.lexsort((np.arange(m), start_s.argmin(axis=1)))
        # Fewer chunks than robots too: where conflicts cap how many robots can work
        # at once, a robot left idle waits less than one squeezed in.
        fewer = [meet[: m - 1]] if m >= 3 else []
        shuffled = random_orders if k < n_serpentines else []
        for pi0 in [meet, *shuffled, *fewer]:
            for reversal in (False, True):
                out.append(_Setup(order, costs, pi0, reversal, k >= n_serpentines))
    return out


def split_work(
    units: Sequence[WorkUnit],
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    drive_speed_m_s: float,
    *,
    safety_distance_m: float,
    seed: int = 0,
    restarts: int = 2,
) -> FleetPlan:
    """Split ``units`` over one robot per depot, minimising the makespan.

    All robots drive at ``drive_speed_m_s`` on the aisle network of ``layout``
    and keep ``safety_distance_m`` (see :mod:`orchard.fleet.schedule`). ``seed``
    draws ``restarts`` extra random chunk-to-robot start orders for the serpentines
    (row blocks start from where robots meet them only). Same inputs and
    seed give the same plan. Robot ``r`` starts at ``depots[r]`` and ends at its
    last unit; robots with no work finish at 0.
    """
    check_speed(drive_speed_m_s, safety_distance_m)
    if not depots:
        raise InputError("a fleet needs at least one robot (depot), got none")
    if isinstance(restarts, bool) or not isinstance(restarts, int) or restarts < 0:
        raise InputError(f"restarts must be an integer >= 0, got {restarts!r}")
    layout.check_points(*point_arrays(depots), what="depot")
    arrays = UnitArrays.of(units, layout)
    m, v = len(depots), float(drive_speed_m_s)
    if not len(arrays):
        timelines = tuple(Timeline(robot=r, depot=d, steps=()) for r, d in enumerate(depots))
        return FleetPlan(tuple(() for _ in depots), np.zeros(m), 0.0, 0.0, 1.0, timelines)
    near = conflict_neighbours(arrays, safety_distance_m)
    done: dict[Routes, Scheduled] = {}
    beaten: dict[Routes, float] = {}  # routes whose schedules reach this bound
    raw_of: dict[Routes, np.ndarray] = {}
    memo = RouteMemo(arrays, depots, layout)  # each route's drives and stretches

    def raw_finish(routes: Routes) -> np.ndarray:
        """Finish times without waits (memoised)."""
        if routes not in raw_of:
            raw_of[routes] = unconstrained_finish(routes, arrays, depots, layout, v)
        return raw_of[routes]

    def evaluate(routes: Routes, bound: float = np.inf) -> Scheduled | None:
        """The routes scheduled with waits; None when they cannot beat ``bound``
        (their makespan without waits, a lower bound on it with waits, is not lower;
        or every schedule tried reaches it)."""
        if routes in done:
            return done[routes]
        if routes in beaten and beaten[routes] <= bound:
            return None
        raw = raw_finish(routes)
        if raw.max() >= bound:
            return None
        result = schedule_with_promotion(routes, arrays, depots, layout, v, near, bound, raw, memo)
        if result is None:
            beaten[routes] = bound
        else:
            done[routes] = result
        return result

    setups = _setups(arrays, depots, layout, v, np.random.default_rng(seed), restarts)
    candidates: list[tuple[bool, float, int, Routes]] = []
    for index, setup in enumerate(setups):
        routes = setup.routes()
        raw = float(raw_finish(routes).max())
        candidates.append((not setup.blocks, raw, index, routes))
    # By makespan without waits, but the best row-block candidate first: its waits are
    # few, so the bound it sets prunes the others early.
    candidates.sort(key=lambda c: (c[1], c[2]))
    first = min((c for c in candidates if not c[0]), default=None, key=lambda c: (c[1], c[2]))
    if first is not None:
        candidates = [first] + [c for c in candidates if c is not first]
    best_span = np.inf
    scheduled: list[tuple[float, int, Routes]] = []
    for _, _, index, routes in candidates:
        result = evaluate(routes, best_span)
        if result is not None and all(routes != r for _, _, r in scheduled):
            best_span = min(best_span, result.span_s)
            scheduled.append((result.span_s, index, routes))
    scheduled.sort(key=lambda c: (c[0], c[1]))
    for _, index, routes in scheduled[:FEEDBACK_CANDIDATES]:
        delay = np.zeros(m)
        for _ in range(FEEDBACK_ROUNDS):
            result = done.get(routes)
            if result is None:
                break
            delay = delay + result.wait_s
            routes = setups[index].routes(delay)
            evaluate(routes, min(s.span_s for s in done.values()))
    best = min(done.values(), key=lambda s: s.span_s)  # first of equals: insertion order
    best = repair_waits(best, evaluate, arrays.service_s)
    best = steal_tails(best, evaluate)
    best = repair_waits(best, evaluate, arrays.service_s)
    budget = min(RELOCATE_MAX_EVALUATIONS, RELOCATE_UNIT_EVALUATIONS // len(arrays))
    best = relocate_units(best, evaluate, budget)
    timelines = timelines_of(best.times, best.routes, units, arrays, depots)
    finish = np.array([t.finish_s for t in timelines])
    lower = makespan_lower_bound(arrays, depots, layout, v)
    span = float(finish.max())
    return FleetPlan(
        routes=best.routes,
        finish_s=finish,
        makespan_s=span,
        lower_bound_s=lower,
        efficiency=lower / span if span > 0 else 1.0,
        timelines=timelines,
    )
