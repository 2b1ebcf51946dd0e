"""OMPL detours: free, longer than the blocked straight line, deterministic, or infeasible."""

import hashlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orchard.collision import CapsuleChecker, FclScene, Move, MovePlanner, plan_detour
from orchard.errors import InputError

RADIUS = 0.1
LO, HI = np.array([-1.0, -2.0, 0.0]), np.array([2.0, 2.0, 2.0])
BUDGET = dict(budget_checks=1500, optimize_checks=400, simplify_checks=150)


def wood() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A branch across the move (0,0,1) -> (1,0,1) and a slanted one beside it."""
    p0 = np.array([[0.5, -1.0, 1.0], [0.2, -1.0, 0.4]])
    p1 = np.array([[0.5, 1.0, 1.0], [0.2, 1.0, 1.6]])
    return p0, p1, np.array([0.05, 0.03])


def query(name: str, seed: int = 7) -> Move:
    """Plan a named query on a freshly built scene (also run in a subprocess below)."""
    scene = FclScene(*wood(), sphere_radius_m=RADIUS)
    a, b = {
        "A": (np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 1.0])),
        "B": (np.array([0.0, 0.3, 0.9]), np.array([1.0, -0.2, 1.1])),
    }[name]
    return plan_detour(a, b, scene, LO, HI, seed=seed, **BUDGET)


def digest(move: Move) -> str:
    return hashlib.sha256(move.path.tobytes()).hexdigest()


def test_branch_across_the_move_forces_a_free_longer_detour() -> None:
    a, b = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 1.0])
    ref = CapsuleChecker(*wood(), RADIUS)
    assert not ref.segment_free(a, b)
    planner = MovePlanner(FclScene(*wood(), sphere_radius_m=RADIUS), LO, HI, seed=1, **BUDGET)
    move = planner.move(a, b, key=3)
    assert move.status == "detour"
    assert np.array_equal(move.path[0], a) and np.array_equal(move.path[-1], b)
    assert np.all(ref.segments_free(move.path[:-1], move.path[1:]))
    assert move.length_m > 1.0
    assert move.length_m == pytest.approx(np.linalg.norm(np.diff(move.path, axis=0), axis=1).sum())
    # the shortest way over the branch (clearance 0.15 at distance 0.5) is ~1.046 m
    assert move.length_m < 1.2
    assert (planner.n_straight_checks, planner.n_blocked, planner.n_ompl_calls) == (1, 1, 1)
    assert planner.n_infeasible == 0


def test_free_move_stays_straight() -> None:
    planner = MovePlanner(CapsuleChecker(*wood(), RADIUS), LO, HI, seed=1, **BUDGET)
    move = planner.move(np.array([0.0, 0.0, 1.5]), np.array([1.0, 0.0, 1.5]))
    assert move.status == "straight" and move.path.shape == (2, 3)
    assert move.length_m == pytest.approx(1.0)
    assert planner.n_ompl_calls == 0


def test_same_query_same_path_in_any_order_and_process() -> None:
    first = digest(query("A"))
    other = query("B")
    again = digest(query("A"))
    assert other.status == "detour"
    assert first == again
    assert digest(query("A", seed=8)) != first  # the seed matters
    code = (
        "import runpy, sys; ns = runpy.run_path(sys.argv[1]); print(ns['digest'](ns['query']('A')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(Path(__file__))],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == first
    assert "leak" not in out.stderr  # OMPL objects stayed local: nanobind reports no leaks


def test_move_planner_key_fixes_the_result_regardless_of_call_order() -> None:
    def planner() -> MovePlanner:
        return MovePlanner(FclScene(*wood(), sphere_radius_m=RADIUS), LO, HI, seed=5, **BUDGET)

    a, b = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 1.0])
    c, d = np.array([0.0, 0.3, 0.9]), np.array([1.0, -0.2, 1.1])
    p1 = planner()
    m1 = p1.move(a, b, key=1)
    p2 = planner()
    p2.move(c, d, key=2)
    m2 = p2.move(a, b, key=1)
    assert np.array_equal(m1.path, m2.path)


def cage(center: np.ndarray, half: float, spacing: float, r: float) -> tuple[np.ndarray, ...]:
    """Capsules tiling the six faces of a cube: a sphere wider than the gaps cannot leave."""
    p0, p1 = [], []
    ticks = np.arange(-half, half + 1e-9, spacing)
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (-half, half):
            for t in ticks:
                a = np.zeros(3)
                a[axis], a[u], a[v] = side, t, -half
                b = a.copy()
                b[v] = half
                p0.append(center + a)
                p1.append(center + b)
    return np.array(p0), np.array(p1), np.full(len(p0), r)


def test_enclosed_goal_is_infeasible() -> None:
    goal = np.array([1.0, 0.0, 1.0])
    scene = FclScene(*cage(goal, 0.3, 0.1, 0.02), sphere_radius_m=RADIUS)
    start = np.array([-0.5, 0.0, 1.0])
    assert scene.point_free(goal) and scene.point_free(start)
    planner = MovePlanner(scene, LO, HI, seed=2, budget_checks=600, optimize_checks=100)
    move = planner.move(start, goal)
    assert move.status == "infeasible" and move.length_m == float("inf")
    assert move.path.shape == (2, 3) and not move.feasible
    assert planner.n_infeasible == 1


def test_endpoint_in_wood_is_infeasible_without_planning() -> None:
    planner = MovePlanner(CapsuleChecker(*wood(), RADIUS), LO, HI, seed=1, **BUDGET)
    move = planner.move(np.array([0.5, 0.0, 1.0]), np.array([1.0, 0.0, 1.5]))
    assert move.status == "infeasible"
    assert planner.n_ompl_calls == 0 and planner.n_infeasible == 1


def test_plan_detour_rejects_bad_boxes() -> None:
    ck = CapsuleChecker(*wood(), RADIUS)
    with pytest.raises(InputError, match="outside the planning box"):
        plan_detour(np.array([5.0, 0, 1]), np.array([1.0, 0, 1]), ck, LO, HI, seed=0)
    with pytest.raises(InputError, match="lo < hi"):
        plan_detour(np.zeros(3), np.ones(3), ck, np.zeros(3), np.array([1, 0, 1]), seed=0)


class _Exploding(CapsuleChecker):
    """A checker that fails mid-plan: the error must come out of plan_detour, not crash."""

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        if self.n_segment_checks >= 5:
            raise ValueError("scene went away")
        return super().segment_free(a, b)


def test_checker_errors_propagate_out_of_ompl() -> None:
    ck = _Exploding(*wood(), RADIUS)
    with pytest.raises(ValueError, match="scene went away"):
        plan_detour(np.array([0.0, 0, 1]), np.array([1.0, 0, 1]), ck, LO, HI, seed=0, **BUDGET)
