"""The base follows the shoulder along the aisle on a side longer than the base (a
hedge given whole), and stays at the access point of a normal tree's side."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from hedges import trellis

from orchard.fleet import load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.base_moves import base_legs_m, base_stops, base_wait_s
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import load_world


def test_base_stops_by_hand() -> None:
    access = np.array([5.0, -1.75, 1.2])
    centres = np.array([[5.3, -0.4, 2.0], [7.0, -0.3, 1.0], [2.0, -0.5, 1.5]])
    stops = base_stops(access, centres, 0.9)
    # within reach of the access point: stays; 2 m east: drives 1.1 m; 3 m west: 2.1 m
    assert np.allclose(stops, [[5.0, -1.75], [6.1, -1.75], [2.9, -1.75]])
    assert np.allclose(base_legs_m(access, stops), [0.0, 1.1, 3.2, 2.1])
    assert np.allclose(base_stops(access, centres, 0.0), access[:2])  # a free tree's base


def test_a_base_slower_than_the_shoulder_makes_the_move_wait() -> None:
    robot = load_robot("ur5-lift")
    assert base_wait_s(1.0, 0.5, robot) == 0.0  # the base drives faster than the shoulder
    slow = replace(robot, drive_speed_m_s=0.1)
    assert base_wait_s(1.0, 0.5, slow) == 5.0 - 1.0 / robot.shoulder_speed_m_s


def _hedge(folder: Path, length_m: float = 8.0) -> Path:
    rng = np.random.default_rng(3)
    n = 200
    xyz = np.column_stack(
        [rng.uniform(0.2, length_m - 0.2, n), rng.normal(0, 0.25, n), rng.uniform(0.6, 2.8, n)]
    )
    xyz[:, 1] = np.where(np.abs(xyz[:, 1]) < 0.07, np.copysign(0.07, xyz[:, 1]), xyz[:, 1])
    trellis(length_m).export(folder / "wood.obj")
    rows = [f"{p[0]:.4f},{p[1]:.4f},{p[2]:.4f}" for p in xyz]
    (folder / "apples.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")
    path = folder / "hedge.toml"
    path.write_text(
        'name = "hedge"\n[tree]\napples_csv = "apples.csv"\nwood_mesh = "wood.obj"\n',
        encoding="utf-8",
    )
    return path


def test_along_a_hedge_the_base_follows_the_shoulder(tmp_path: Path) -> None:
    world = load_world(str(_hedge(tmp_path)))
    robot = load_robot("ur5-lift")
    plan = plan_world(world, robot, PlanParams(seed=1))
    centres = {z.id: z.center for t in plan.trees for z in t.zones}
    steps = [s for r in plan.routes for s in r.steps]
    along = np.array([abs(centres[s.zone][0] - s.base_xy[0]) for s in steps])
    assert along.max() <= robot.base_length_m / 2.0 + 1e-9
    assert len({round(float(s.base_xy[0]), 6) for s in steps}) > 4  # the base moved
    out = write_plan(plan, tmp_path / "out")
    assert validate_plan(out) == []


def test_a_normal_trees_base_stays_in_front_of_it() -> None:
    plan = plan_world(load_world("demo"), load_robot("ur5-lift"), PlanParams(fleet=2))
    access = {s.unit: s.access_xyz[:2] for t in plan.trees for s in t.sides}
    for route in plan.routes:
        for step in route.steps:
            assert np.array_equal(step.base_xy, access[step.unit])


def test_a_hedges_quick_continuation_keeps_its_base_following(tmp_path: Path) -> None:
    """The continuation keeps a hedge's zones; its sides' bases must follow the shoulder
    as in the parent plan (found by fuzzing: every step's base stayed at the access
    point, and the continuation failed its validation)."""
    from orchard.field.run import run_replan, run_simulate
    from orchard.field.simulate import FieldModel

    path = _hedge(tmp_path)
    plan = plan_world(load_world(str(path)), load_robot("ur5-lift"), PlanParams(seed=1))
    parent = write_plan(plan, tmp_path / "parent")
    events = tmp_path / "events.jsonl"
    run_simulate(parent, events, FieldModel(pick_failure=0.1, seed=3))
    half = plan.metrics.makespan_s / 2
    out = tmp_path / "continued"
    run_replan(parent, events, half, out, world=str(path), pictures=False)
    assert validate_plan(out) == []


def test_a_robot_down_past_t_with_nothing_left_finishes_at_t(tmp_path: Path) -> None:
    """One hedge, two robots; r1 breaks down before T and comes back after it, and the
    continuation gives all the work to r0: r1's finish_s is T, not its return (found
    by fuzzing: the return time became its finish_s and the plan's makespan, and the
    continuation failed its own validation)."""
    from orchard.field.run import run_replan, run_simulate
    from orchard.field.simulate import Breakdown, FieldModel

    path = _hedge(tmp_path)
    plan = plan_world(load_world(str(path)), load_robot("ur5-lift"), PlanParams(seed=1, fleet=2))
    parent = write_plan(plan, tmp_path / "parent")
    events = tmp_path / "events.jsonl"
    run_simulate(parent, events, FieldModel(seed=3, down=(Breakdown("r1", 60.0, 7200.0),)))
    out = tmp_path / "continued"
    run_replan(parent, events, 120.0, out, world=str(path), pictures=False, rezone="all")
    data = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    idle = [r for r in data["robots"] if not r["route"]]
    assert idle and all(r["finish_s"] == 120.0 for r in idle)
    assert validate_plan(out) == []
