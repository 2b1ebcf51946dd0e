"""Rules every plan obeys, checked here by the test's own arithmetic on the plan dict."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
import pytest
from plan_worlds import detour_tree, stick_block, trunk_tree

from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_to_dict
from orchard.world import World, single_tree_world

CASES: dict[str, tuple[Any, PlanParams]] = {
    "block, 2 robots": (stick_block, PlanParams(fleet=2)),
    "block, 1 robot, hopp": (stick_block, PlanParams(fleet=1, zoning="hopp", seed=3)),
    "block 2x3, 3 robots, beta 1.2": (
        lambda: stick_block(2, 3, apples=10, seed=4),
        PlanParams(fleet=3, beta_m=1.2),
    ),
    "detour tree": (lambda: single_tree_world("detour", detour_tree()), PlanParams()),
    "trunk tree": (lambda: single_tree_world("trunk", trunk_tree()), PlanParams()),
}


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def planned(request: pytest.FixtureRequest, ur5: Robot) -> tuple[World, dict[str, Any]]:
    build, params = CASES[request.param]
    world = build()
    return world, plan_to_dict(plan_world(world, ur5, params))


def picks(plan: dict[str, Any]) -> list[str]:
    return [a for r in plan["robots"] for s in r["route"] for a in s["picks"]]


def test_every_apple_once_in_picks_or_unreachable(planned: tuple[World, dict[str, Any]]) -> None:
    world, plan = planned
    every = [f"{t.id}-a{i}" for t in world.trees for i in range(t.n_apples)]
    assert [a["id"] for a in plan["apples"]] == every
    unreachable = [u["apple"] for u in plan["unreachable"]]
    assert all(u["reason"].strip() for u in plan["unreachable"])
    counts = Counter(picks(plan) + unreachable)
    assert sorted(counts) == sorted(every)
    assert set(counts.values()) == {1}


def test_zone_apples_within_half_beta(planned: tuple[World, dict[str, Any]]) -> None:
    world, plan = planned
    xyz = {a["id"]: np.array(a["xyz"]) for a in plan["apples"]}
    half = plan["beta_m"] / 2.0
    for zone in plan["zones"]:
        centre = np.array(zone["center"])
        d = [float(np.linalg.norm(xyz[a] - centre)) for a in zone["apples"]]
        assert zone["apples"] and max(d) <= half + 1e-9, zone["id"]


def test_each_step_picks_exactly_its_zone(planned: tuple[World, dict[str, Any]]) -> None:
    _, plan = planned
    zones = {z["id"]: z for z in plan["zones"]}
    steps = [s for r in plan["robots"] for s in r["route"]]
    assert sorted(s["zone"] for s in steps) == sorted(zones)  # each zone worked once
    for step in steps:
        zone = zones[step["zone"]]
        assert sorted(step["picks"]) == sorted(zone["apples"])
        assert all(a.startswith(zone["tree"] + "-") for a in step["picks"])


def test_bounds_hold(planned: tuple[World, dict[str, Any]]) -> None:
    _, plan = planned
    m = plan["metrics"]
    assert m["zones"] == len(plan["zones"])
    assert 1 <= m["zones_lower_bound"] <= m["zones"]
    finish = max(r["finish_s"] for r in plan["robots"])
    assert m["makespan_s"] == pytest.approx(finish, abs=1e-9)
    assert 0 < m["makespan_lower_bound_s"] <= m["makespan_s"] + 1e-9


def test_times_add_up(planned: tuple[World, dict[str, Any]]) -> None:
    """Each step lasts its move, the robot's setup, its arm path and picks, and steps
    follow in order."""
    _, plan = planned
    xyz = {a["id"]: np.array(a["xyz"]) for a in plan["apples"]}
    centres = {z["id"]: np.array(z["center"]) for z in plan["zones"]}
    for robot in plan["robots"]:
        clock = 0.0
        for step in robot["route"]:
            pts = np.vstack([centres[step["zone"]], *[xyz[a] for a in step["picks"]]])
            loop = np.vstack([pts, pts[:1]])
            arm_m = float(np.linalg.norm(np.diff(loop, axis=0), axis=1).sum())
            work_s = (
                robot["setup_s"]
                + arm_m / robot["arm_speed_m_s"]
                + len(step["picks"]) * robot["pick_s"]
            )
            assert step["start_s"] >= clock - 1e-9
            assert step["end_s"] - step["start_s"] == pytest.approx(
                step["move"]["time_s"] + work_s, abs=1e-6
            )
            clock = step["end_s"]
        assert robot["finish_s"] == pytest.approx(clock, abs=1e-9)
