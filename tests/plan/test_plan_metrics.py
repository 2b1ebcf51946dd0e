"""The plan's zone bounds over the candidates: each tree's LP value rounded up, summed."""

from __future__ import annotations

from orchard.plan.metrics import candidate_bound, plan_metrics
from orchard.plan.results import TreePlan, TreeStats


def _tree(name: str, lp: float) -> TreePlan:
    return TreePlan(name, (), (), (), 0, TreeStats(), zones_candidate_lp_bound=lp)


def test_each_tree_rounds_its_lp_value_up_and_the_plan_adds_them() -> None:
    # by hand: 3.2 -> 4, 12.56 -> 13, 4.0 -> 4, 0 (hopp) -> 0; sum 21 against 19.76
    trees = [_tree("a", 3.2), _tree("b", 12.56), _tree("c", 4.0), _tree("d", 0.0)]
    assert [candidate_bound(t) for t in trees] == [4, 13, 4, 0]
    m = plan_metrics(trees, [], 0.0)
    assert m.zones_candidate_bound == 21
    assert abs(m.zones_candidate_lp_bound - 19.76) < 1e-9


def test_an_lp_value_a_hair_above_a_whole_number_is_that_number() -> None:
    # floating-point noise on an LP value of exactly 3 must not claim 4 zones
    assert candidate_bound(_tree("a", 3.0 + 1e-9)) == 3
    assert candidate_bound(_tree("a", 3.0 - 1e-9)) == 3
