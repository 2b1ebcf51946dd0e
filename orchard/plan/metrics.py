"""Plan-wide figures: zones and their bound, path lengths, makespan and its bound."""

from __future__ import annotations

import math
from collections.abc import Sequence

from orchard.plan.results import PlanMetrics, RobotRoute, TreePlan, TreeStats


def plan_metrics(
    trees: Sequence[TreePlan], routes: Sequence[RobotRoute], makespan_lower_bound_s: float
) -> PlanMetrics:
    stats = sum((t.stats for t in trees), TreeStats())
    steps = [s for r in routes for s in r.steps]
    makespan = max((r.finish_s for r in routes), default=0.0)
    first_gap = sum(r.steps[0].start_s for r in routes if r.steps)
    gaps = sum(
        b.start_s - a.end_s for r in routes for a, b in zip(r.steps[:-1], r.steps[1:], strict=True)
    )
    return PlanMetrics(
        zones=sum(len(t.zones) for t in trees),
        zones_lower_bound=sum(t.zones_lower_bound for t in trees),
        shoulder_moves=sum(1 for s in steps if s.shoulder_m > 0),
        shoulder_m=sum(s.shoulder_m for s in steps),
        arm_m=sum(s.arm_m for s in steps),
        drive_m=sum(s.drive_m for s in steps),
        makespan_s=makespan,
        makespan_lower_bound_s=makespan_lower_bound_s,
        efficiency=(makespan_lower_bound_s / makespan) if makespan > 0 else 1.0,
        unreachable=sum(len(t.unreachable) for t in trees),
        straight_checks=stats.straight_checks,
        blocked_moves=stats.blocked_moves,
        ompl_calls=stats.ompl_calls,
        infeasible_moves=stats.infeasible_moves,
        centers_moved=stats.centers_moved,
        zones_split=stats.zones_split,
        wait_s=gaps + first_gap,
        zones_candidate_lp_bound=sum(t.zones_candidate_lp_bound for t in trees),
        zones_candidate_bound=sum(candidate_bound(t) for t in trees),
    )


def candidate_bound(tree: TreePlan) -> int:
    """The fewest zones any cover of the tree's apples from its candidate positions needs,
    as its LP proves: the LP value rounded up (a zone count is a whole number). The LP
    value is certified (a scaled dual), so rounding up after a tolerance far above its
    floating-point error stays a bound. Trees are zoned apart, so the plan's bound is
    the sum over trees."""
    return max(0, math.ceil(tree.zones_candidate_lp_bound - LP_ROUNDING_TOLERANCE))


LP_ROUNDING_TOLERANCE = 1e-6
