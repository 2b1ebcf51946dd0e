"""Property: random valid trees always give plans that the independent validator passes.

Each example is a small free-standing tree (a trunk, a few branches, apples hanging
around it), planned with the default zoning and written; ``orchard.validate`` must
find nothing, and every apple is picked once or reported unreachable with a reason.
Deterministic (``derandomize``) and bounded, so CI is stable and fast.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchard.fleet import load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import single_tree_world
from orchard.world.tree import Tree

ROBOT = load_robot("ur5-lift")
SETTINGS = settings(
    max_examples=6,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    database=None,
)


def _tree(seed: int, n_apples: int, n_branches: int, height_m: float) -> Tree:
    rng = np.random.default_rng(seed)
    p0 = [np.array([0.0, 0.0, 0.0])]
    p1 = [np.array([0.0, 0.0, height_m])]
    radius = [0.06]
    for _ in range(n_branches):
        z = rng.uniform(0.6, height_m - 0.2)
        direction = rng.normal(size=3) * [1.0, 1.0, 0.3]
        direction /= np.linalg.norm(direction)
        p0.append(np.array([0.0, 0.0, z]))
        p1.append(np.array([0.0, 0.0, z]) + rng.uniform(0.3, 0.8) * direction)
        radius.append(rng.uniform(0.01, 0.03))
    # apples hang a little below random points of the branches, clear of the wood
    k = rng.integers(1, len(p0), size=n_apples)
    t = rng.uniform(0.3, 1.0, size=n_apples)
    a0, a1, br = np.array(p0)[k], np.array(p1)[k], np.array(radius)[k]
    apples = a0 + t[:, None] * (a1 - a0) - np.column_stack([0 * t, 0 * t, br + 0.045])
    return Tree("t0", np.zeros(3), apples, np.full(n_apples, 0.0375), p0, p1, radius)


@SETTINGS
@given(
    seed=st.integers(0, 10_000),
    n_apples=st.integers(1, 40),
    n_branches=st.integers(1, 6),
    height_m=st.floats(1.5, 3.2),
)
def test_random_trees_give_plans_that_validate(
    seed: int, n_apples: int, n_branches: int, height_m: float
) -> None:
    tree = _tree(seed, n_apples, n_branches, height_m)
    plan = plan_world(single_tree_world("random", tree), ROBOT, PlanParams(seed=seed % 97))
    picked = [a for z in plan.trees[0].zones for a in z.picks] if plan.trees else []
    lost = [a for a, _ in plan.trees[0].unreachable] if plan.trees else []
    assert sorted(picked + lost) == list(range(n_apples))
    assert picked  # apples hanging in the open below their branches are reachable
    with tempfile.TemporaryDirectory() as tmp:
        folder = write_plan(plan, Path(tmp) / "plan")
        assert validate_plan(folder) == []
