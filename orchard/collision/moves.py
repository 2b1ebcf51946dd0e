"""Shoulder moves: straight where the sweep is free, OMPL detours only where it is blocked."""

from __future__ import annotations

import numpy as np

from orchard.collision.detour import ompl_seed, plan_detour
from orchard.collision.interfaces import Checker
from orchard.collision.move import Move

__all__ = ["Move", "MovePlanner"]

ESCALATION = (10, 100)  # budgets of the searches again, as multiples of budget_checks


class MovePlanner:
    """Plans shoulder moves inside the box ``lo..hi`` and counts its work.

    ``move(a, b, key=k)`` is a pure function of ``(a, b, seed, key)`` and the
    scene: ``key`` (a stable integer such as a pair index) is mixed into the seed,
    so results do not depend on the order of calls. Endpoints in wood give an
    infeasible move; a blocked straight move is handed to :func:`plan_detour`.

    A detour that finds no path within ``budget_checks`` is searched again with
    ``ESCALATION`` times that budget (a narrow passage, as between the canopies of a
    super-spindle row, needs more samples than an open one), before the move is called
    infeasible; moves found at the first budget are as before.

    ``confirm``: an exact checker (FCL) for what the plan keeps; ``checker`` then only
    drives OMPL's search (e.g. the faster :class:`~orchard.collision.fast.KernelChecker`).
    Endpoints and straight moves are checked with ``confirm``, every segment of a
    detour is confirmed with it, and a detour it refuses is planned again with
    ``confirm`` driving the search.
    """

    def __init__(
        self,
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
        confirm: Checker | None = None,
    ) -> None:
        self.checker = checker
        self.confirm = checker if confirm is None else confirm
        self.lo = np.asarray(lo, dtype=np.float64).reshape(3)
        self.hi = np.asarray(hi, dtype=np.float64).reshape(3)
        self.seed = int(seed)
        self.budget_checks = int(budget_checks)
        self.optimize_checks = int(optimize_checks)
        self.simplify_checks = int(simplify_checks)
        self.resolution_m = float(resolution_m)
        self.optimizer = optimizer
        self.n_moves = 0
        self.n_straight_checks = 0
        self.n_blocked = 0
        self.n_ompl_calls = 0
        self.n_infeasible = 0

    def move(self, a: np.ndarray, b: np.ndarray, *, key: int = 0) -> Move:
        """The move ``a -> b``: straight, detour or infeasible."""
        a = np.asarray(a, dtype=np.float64).reshape(3)
        b = np.asarray(b, dtype=np.float64).reshape(3)
        self.n_moves += 1
        if not (self.confirm.point_free(a) and self.confirm.point_free(b)):
            self.n_infeasible += 1
            return Move.infeasible(a, b)
        self.n_straight_checks += 1
        if self.confirm.segment_free(a, b):
            return Move.straight(a, b)
        self.n_blocked += 1
        self.n_ompl_calls += 1
        move = self._detour(a, b, key, self.checker)
        if move.status == "detour" and self.confirm is not self.checker:
            p = move.path
            if not all(self.confirm.segment_free(p[i], p[i + 1]) for i in range(len(p) - 1)):
                move = self._detour(a, b, key, self.confirm)
        if move.status == "infeasible":
            self.n_infeasible += 1
        return move

    def _detour(self, a: np.ndarray, b: np.ndarray, key: int, checker: Checker) -> Move:
        move = self._search(a, b, key, checker, self.budget_checks)
        for factor in ESCALATION:
            if move.status != "infeasible":
                break
            move = self._search(a, b, key, checker, self.budget_checks * factor)
        return move

    def _search(
        self, a: np.ndarray, b: np.ndarray, key: int, checker: Checker, budget: int
    ) -> Move:
        return plan_detour(
            a,
            b,
            checker,
            self.lo,
            self.hi,
            seed=ompl_seed(self.seed, key),
            budget_checks=budget,
            optimize_checks=self.optimize_checks,
            simplify_checks=self.simplify_checks,
            resolution_m=self.resolution_m,
            optimizer=self.optimizer,
        )
