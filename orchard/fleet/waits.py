"""Fewer safety waits: robot priorities and local reordering around waits."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from orchard.fleet.layout import AisleLayout, AislePoint
from orchard.fleet.schedule import (
    Neighbours,
    RouteMemo,
    default_priority,
    route_drives,
    schedule_arrays,
    unconstrained_finish,
)
from orchard.fleet.work import UnitArrays

PROMOTIONS = 2  # times a waiting critical robot is moved to the front of the priority
REPAIR_EVALUATIONS = 24  # schedules tried by repair_waits

Routes = tuple[tuple[int, ...], ...]
RobotTimes = tuple[np.ndarray, np.ndarray, np.ndarray]  # drive_m, drive start, arrival


@dataclass(frozen=True, eq=False)
class Scheduled:
    """Routes with safety-checked times; ``wait_s`` per robot."""

    span_s: float
    routes: Routes
    times: list[RobotTimes]
    finish_s: np.ndarray
    wait_s: np.ndarray

    def step_waits(self, service_s: np.ndarray, robot: int) -> np.ndarray:
        """Wait before each step of ``robot`` (standing, before driving on)."""
        _, leave, arrive = self.times[robot]
        route = np.asarray(self.routes[robot], dtype=np.int64)
        if not len(route):
            return np.zeros(0)
        ready = np.r_[0.0, arrive[:-1] + service_s[route[:-1]]]
        return leave - ready


def schedule_with_promotion(
    routes: Routes,
    units: UnitArrays,
    depots: Sequence[AislePoint],
    layout: AisleLayout,
    v: float,
    near: Neighbours,
    bound_s: float = np.inf,
    raw_s: np.ndarray | None = None,
    memo: RouteMemo | None = None,
) -> Scheduled | None:
    """Schedule longest route first; while the critical robot had to wait, move it to
    the front of the priority and schedule again (``PROMOTIONS`` times at most).

    Only schedules with a makespan below ``bound_s`` count: a try is given up as soon
    as one robot cannot end before the bound (or before the best try so far), and that
    robot is the one promoted. None when no try beats ``bound_s``. ``raw_s``: the
    finish times without waits, when known; ``memo``: the routes' parts kept from
    earlier schedules (:class:`~orchard.fleet.schedule.RouteMemo`)."""
    raw = unconstrained_finish(routes, units, depots, layout, v) if raw_s is None else raw_s
    priority = default_priority(raw)
    drives = route_drives(routes, units, depots, layout, memo)
    best: Scheduled | None = None
    for _ in range(PROMOTIONS + 1):
        deadline = bound_s if best is None else min(bound_s, best.span_s)
        times = schedule_arrays(
            routes, units, depots, layout, v, near, priority, deadline, drives, memo
        )
        if isinstance(times, int):
            critical = times
        else:
            finish = np.array(
                [
                    t[2][-1] + units.service_s[r[-1]] if r else 0.0
                    for t, r in zip(times, routes, strict=True)
                ]
            )
            span = float(finish.max(initial=0.0))
            if span < bound_s and (best is None or span < best.span_s):
                best = Scheduled(span, routes, times, finish, finish - raw)
            critical = int(np.argmax(finish))
            if finish[critical] <= raw[critical]:
                break
        if priority[0] == critical:
            break
        priority = [critical] + [r for r in priority if r != critical]
    return best


def _moves(route: tuple[int, ...], i: int) -> list[tuple[int, ...]]:
    """Small reorders around step ``i``: swap with the next or previous unit, or
    serve it two units later."""
    r = list(route)
    out = []
    if i + 1 < len(r):
        out.append(r[:i] + [r[i + 1], r[i]] + r[i + 2 :])
    if i >= 1:
        out.append(r[: i - 1] + [r[i], r[i - 1]] + r[i + 1 :])
    if i + 2 < len(r):
        out.append(r[:i] + [r[i + 1], r[i + 2], r[i]] + r[i + 3 :])
    return [tuple(m) for m in out]


def repair_waits(
    plan: Scheduled,
    evaluate: Callable[[Routes, float], Scheduled | None],
    service_s: np.ndarray,
) -> Scheduled:
    """Reorder units locally around the waits of the critical robot while the
    makespan drops, within ``REPAIR_EVALUATIONS`` tries (first improvement).
    ``evaluate(routes, bound)`` schedules routes, or returns None when they cannot
    beat ``bound``."""
    budget = REPAIR_EVALUATIONS
    while budget > 0:
        robot = int(np.argmax(plan.finish_s))
        waits = plan.step_waits(service_s, robot)
        improved = False
        for i in np.flatnonzero(waits > 1e-9).tolist():
            for route in _moves(plan.routes[robot], i):
                if budget <= 0:
                    return plan
                budget -= 1
                routes = plan.routes[:robot] + (route,) + plan.routes[robot + 1 :]
                trial = evaluate(routes, plan.span_s)
                if trial is not None and trial.span_s < plan.span_s - 1e-9:
                    plan, improved = trial, True
                    break
            if improved:
                break
        if not improved:
            return plan
    return plan


STEAL_EVALUATIONS = 48  # schedules tried by steal_tails
STEAL_HELPERS = 3  # earliest-finishing robots offered the critical robot's last unit


def _slowest(plan: Scheduled) -> tuple[int, tuple, list[int]]:
    """The robot finishing last, its route, and the others from the earliest to finish."""
    critical = int(np.argmax(plan.finish_s))
    helpers = [int(j) for j in np.argsort(plan.finish_s, kind="stable") if j != critical]
    return critical, plan.routes[critical], helpers


def steal_tails(
    plan: Scheduled,
    evaluate: Callable[[Routes, float], Scheduled | None],
) -> Scheduled:
    """Robots that finish early take over the tail of the slowest robot's work: its
    last unit moves to the end of the route of one of the ``STEAL_HELPERS`` robots
    that finish first, while the makespan drops (first improvement, within
    ``STEAL_EVALUATIONS`` schedules)."""
    budget = STEAL_EVALUATIONS
    while budget > 0:
        critical, route, helpers = _slowest(plan)
        if len(route) < 2:
            return plan
        improved = False
        for j in helpers[:STEAL_HELPERS]:
            if budget <= 0:
                break
            budget -= 1
            routes = list(plan.routes)
            routes[critical] = route[:-1]
            routes[j] = plan.routes[j] + (route[-1],)
            trial = evaluate(tuple(routes), plan.span_s)
            if trial is not None and trial.span_s < plan.span_s - 1e-9:
                plan, improved = trial, True
                break
        if not improved:
            return plan
    return plan


RELOCATE_UNIT_EVALUATIONS = 60_000  # relocate_units tries about this many units scheduled
RELOCATE_MAX_EVALUATIONS = 1000


def relocate_units(
    plan: Scheduled,
    evaluate: Callable[[Routes, float], Scheduled | None],
    budget: int,
) -> Scheduled:
    """Move one unit of the slowest robot into another robot's route, at any position,
    while the makespan drops (first improvement, within ``budget`` schedules). Its
    units from last to first, the others' robots from the earliest to finish."""
    while budget > 0:
        critical, route, helpers = _slowest(plan)
        if len(route) < 2:
            return plan
        improved = False
        for i in range(len(route) - 1, -1, -1):
            for j in helpers:
                target = plan.routes[j]
                for pos in range(len(target), -1, -1):
                    if budget <= 0:
                        return plan
                    budget -= 1
                    routes = list(plan.routes)
                    routes[critical] = route[:i] + route[i + 1 :]
                    routes[j] = target[:pos] + (route[i],) + target[pos:]
                    trial = evaluate(tuple(routes), plan.span_s)
                    if trial is not None and trial.span_s < plan.span_s - 1e-9:
                        plan, improved = trial, True
                        break
                if improved:
                    break
            if improved:
                break
        if not improved:
            return plan
    return plan
