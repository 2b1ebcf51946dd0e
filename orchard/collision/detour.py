"""Detours around wood for blocked shoulder moves, planned with OMPL 2.0 (nanobind).

Two phases, each a fresh ``SimpleSetup`` on ``RealVectorStateSpace(3)``: RRTConnect
for feasibility, then an asymptotically optimal planner (AORRTC by default) for
a short path; each stops on a budget of collision checks counted in our own
callbacks, and each result is simplified under a check budget too. The shorter
path whose every segment passes an exact ``segment_free`` re-check wins.

Determinism: OMPL draws every RNG's seed from one process-wide seed generator.
``ompl.util.RNG.setSeed`` re-seeds that generator even after RNGs exist (OMPL
logs "Random number generation already started ..." but the re-seed does take
effect), so seeding right before building each phase's objects makes a query's
result depend only on its inputs and seed, not on earlier queries. Do not run
two plans concurrently in threads of one process (their seed draws would mix).
All OMPL objects are local to the call; none is stored or returned.
"""

from __future__ import annotations

from collections.abc import Callable
from traceback import format_exception

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from orchard.collision.interfaces import Checker
from orchard.collision.move import Move, polyline_length
from orchard.errors import InputError, PlanningError

OPTIMIZERS = ("AORRTC", "BITstar", "none")


def ompl_seed(seed: int, key: int = 0, phase: int = 0) -> int:
    """A seed in ``1..2**31-1`` mixed from any integers (OMPL rejects 0)."""
    entropy = [int(seed) % 2**64, int(key) % 2**64, int(phase)]
    word = int(np.random.SeedSequence(entropy).generate_state(1, dtype=np.uint32)[0])
    return 1 + word % (2**31 - 1)


class _Counter:
    """Counts checks for the budget and keeps the first error raised inside a callback."""

    def __init__(self, limit: int) -> None:
        self.n = 0
        self.limit = limit
        self.error: BaseException | None = None

    def stop(self) -> bool:
        return self.n >= self.limit or self.error is not None

    def fail(self, exc: BaseException) -> None:
        """Keep ``exc`` without its traceback: the frames would keep OMPL objects alive."""
        if self.error is None:
            exc.add_note("raised inside an OMPL callback:\n" + "".join(format_exception(exc)))
            self.error = exc.with_traceback(None)


class _SweptMotion(ob.MotionValidator):
    """Exact motion check: the sphere swept along ``s1 -> s2`` (two-argument overload only)."""

    def __init__(self, si: ob.SpaceInformation, check: Callable[[ob.State, ob.State, bool], bool]):
        super().__init__(si)
        self._check = check

    def checkMotion(self, s1: ob.State, s2: ob.State, *rest: object) -> bool:  # noqa: N802
        return self._check(s1, s2, bool(rest))


def _phase(
    planner_name: str,
    start: np.ndarray,
    goal: np.ndarray,
    checker: Checker,
    lo: np.ndarray,
    hi: np.ndarray,
    seed: int,
    budget_checks: int,
    simplify_checks: int,
    resolution_m: float,
) -> tuple[np.ndarray | None, BaseException | None]:
    """One seeded OMPL solve + simplify: ``(waypoints or None, error from a callback)``.

    Errors are returned, not raised, so that no traceback keeps this frame's OMPL
    objects alive.
    """
    ou.RNG.setSeed(seed)
    counter = _Counter(budget_checks)
    # a checker that takes coordinates as floats is asked so (no arrays per check)
    point_xyz = getattr(checker, "point_free_xyz", None)
    segment_xyz = getattr(checker, "segment_free_xyz", None)

    def state_ok(s: ob.State) -> bool:
        counter.n += 1
        try:
            if point_xyz is not None:
                return bool(point_xyz(s[0], s[1], s[2]))
            return bool(checker.point_free(np.array([s[0], s[1], s[2]])))
        except BaseException as exc:  # must not unwind through C++
            counter.fail(exc)
            return False

    def motion_ok(s1: ob.State, s2: ob.State, overload3: bool) -> bool:
        counter.n += 1
        try:
            if overload3:
                raise PlanningError("OMPL called the 3-argument checkMotion overload")
            if segment_xyz is not None:
                return bool(segment_xyz(s1[0], s1[1], s1[2], s2[0], s2[1], s2[2]))
            a = np.array([s1[0], s1[1], s1[2]])
            b = np.array([s2[0], s2[1], s2[2]])
            return bool(checker.segment_free(a, b))
        except BaseException as exc:
            counter.fail(exc)
            return False

    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i in range(3):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(state_ok)
    si = ss.getSpaceInformation()
    si.setMotionValidator(_SweptMotion(si, motion_ok))
    si.setStateValidityCheckingResolution(min(1.0, resolution_m / space.getMaximumExtent()))
    s, g = si.allocState(), si.allocState()
    for i in range(3):
        s[i] = float(start[i])
        g[i] = float(goal[i])
    ss.setStartAndGoalStates(s, g)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    planner = getattr(og, planner_name)(si)
    ss.setPlanner(planner)
    ss.setup()
    ss.solve(ob.PlannerTerminationCondition(counter.stop))
    if counter.error is not None or not ss.haveExactSolutionPath():
        return None, counter.error
    counter.limit = counter.n + simplify_checks
    ss.simplifySolution(ob.PlannerTerminationCondition(counter.stop))
    if counter.error is not None:
        return None, counter.error
    path = ss.getSolutionPath()
    pts = np.array(
        [[path.getState(i)[j] for j in range(3)] for i in range(path.getStateCount())],
        dtype=np.float64,
    )
    return pts, None


def _clean(pts: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Pin the exact endpoints and drop repeated waypoints."""
    pts = pts.copy()
    pts[0], pts[-1] = start, goal
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(np.diff(pts, axis=0) != 0.0, axis=1)
    out = pts[keep]
    return out if len(out) >= 2 else np.stack([start, goal])


def _all_free(pts: np.ndarray, checker: Checker) -> bool:
    return all(checker.segment_free(pts[i], pts[i + 1]) for i in range(len(pts) - 1))


def plan_detour(
    start: np.ndarray,
    goal: np.ndarray,
    checker: Checker,
    lo: np.ndarray,
    hi: np.ndarray,
    *,
    seed: int,
    budget_checks: int = 3000,
    optimize_checks: int = 1000,
    simplify_checks: int = 300,
    resolution_m: float = 0.01,
    optimizer: str = "AORRTC",
) -> Move:
    """A collision-free path ``start -> goal`` inside the box ``lo..hi``, or an infeasible Move.

    ``budget_checks``: collision checks RRTConnect may spend to find any path;
    ``optimize_checks``: checks for the optimiser (``optimizer``: AORRTC, BITstar or
    none); ``simplify_checks``: checks for simplifying each phase's path. A check is
    one ``point_free`` or ``segment_free`` call. Same inputs and ``seed`` => the
    identical path, bit for bit, in any process and after any other query.
    """
    a = np.asarray(start, dtype=np.float64).reshape(3)
    b = np.asarray(goal, dtype=np.float64).reshape(3)
    lo_ = np.asarray(lo, dtype=np.float64).reshape(3)
    hi_ = np.asarray(hi, dtype=np.float64).reshape(3)
    if not np.all(hi_ > lo_):
        raise InputError(f"planning box needs lo < hi, got lo {lo_.tolist()} hi {hi_.tolist()}")
    for name, p in (("start", a), ("goal", b)):
        if not (np.all(np.isfinite(p)) and np.all(p >= lo_) and np.all(p <= hi_)):
            raise InputError(
                f"{name} {p.tolist()} lies outside the planning box {lo_.tolist()}..{hi_.tolist()}"
            )
    if optimizer not in OPTIMIZERS:
        raise InputError(f"optimizer must be one of {OPTIMIZERS}, got {optimizer!r}")
    if budget_checks < 1 or optimize_checks < 0 or simplify_checks < 0:
        raise InputError(
            f"check budgets must be positive, got {budget_checks}, {optimize_checks}, "
            f"{simplify_checks}"
        )
    if not (resolution_m > 0.0):
        raise InputError(f"resolution_m must be > 0, got {resolution_m}")
    if not (checker.point_free(a) and checker.point_free(b)):
        return Move.infeasible(a, b)
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        phases = [("RRTConnect", budget_checks)]
        if optimizer != "none" and optimize_checks > 0:
            phases.append((optimizer, optimize_checks))
        best: np.ndarray | None = None
        for k, (name, budget) in enumerate(phases):
            pts, error = _phase(
                name, a, b, checker, lo_, hi_, ompl_seed(seed, 0, k), budget,
                simplify_checks, resolution_m,
            )  # fmt: skip
            if error is not None:
                raise error
            if pts is None:
                if k == 0:
                    break  # RRTConnect found nothing: call it infeasible
                continue
            pts = _clean(pts, a, b)
            if not _all_free(pts, checker):
                continue
            if best is None or polyline_length(pts) < polyline_length(best):
                best = pts
    finally:
        ou.setLogLevel(previous)
    if best is None:
        return Move.infeasible(a, b)
    return Move(best, polyline_length(best), "detour")
