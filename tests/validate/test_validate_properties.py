"""Property-based: random corruptions of a good plan that break a rule are always reported
(a finding, never an exception), and random consistent edits keep it clean.

Deterministic (``derandomize=True``) and bounded, so CI runs the same examples every time.
The good plan (six stick trees, two robots) is planned once per session (conftest).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mutate import delay
from validate_world import GoodPlan

from orchard.validate import Finding, validate_plan_data

Plan = dict[str, Any]
SETTINGS = settings(
    derandomize=True,
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    database=None,
)


def leaves(node: Any, place: tuple[Any, ...] = ()) -> list[tuple[tuple[Any, ...], Any]]:
    """Every (path, value) of the JSON tree whose value is not a dict or a list."""
    if isinstance(node, dict):
        return [x for k, v in node.items() for x in leaves(v, (*place, k))]
    if isinstance(node, list):
        return [x for i, v in enumerate(node) for x in leaves(v, (*place, i))]
    return [(place, node)]


def put(plan: Plan, place: tuple[Any, ...], value: Any) -> None:
    node: Any = plan
    for key in place[:-1]:
        node = node[key]
    node[place[-1]] = value


def report(good: GoodPlan, plan: Plan) -> list[Finding]:
    return validate_plan_data(plan, good.mesh)  # raises nothing, or the test fails


def picks(plan: Plan) -> list[tuple[int, int, int]]:
    """(robot, step, pick) of every pick."""
    return [
        (r, i, k)
        for r, robot in enumerate(plan["robots"])
        for i, step in enumerate(robot["route"])
        for k in range(len(step["picks"]))
    ]


# Keys the plan contract (and the validator's checks) need, as paths with "*" for an index.
REQUIRED = [
    ("format",),
    ("world",),
    ("beta_m",),
    ("apples",),
    ("zones",),
    ("robots",),
    ("unreachable",),
    ("metrics",),
    ("world", "name"),
    ("world", "apples"),
    ("apples", "*", "id"),
    ("apples", "*", "xyz"),
    ("apples", "*", "tree"),
    ("zones", "*", "id"),
    ("zones", "*", "center"),
    ("zones", "*", "apples"),
    ("robots", "*", "id"),
    ("robots", "*", "model"),
    ("robots", "*", "depot"),
    ("robots", "*", "route"),
    ("robots", "*", "finish_s"),
    ("robots", "*", "reach_m"),
    ("robots", "*", "arm_radius_m"),
    ("robots", "*", "stem_allowance_m"),
    ("robots", "*", "shoulder_radius_m"),
    ("robots", "*", "arm_speed_m_s"),
    ("robots", "*", "pick_s"),
    ("robots", 0, "route", "*", "zone"),
    ("robots", 0, "route", "*", "move"),
    ("robots", 0, "route", "*", "picks"),
    ("robots", 0, "route", "*", "start_s"),
    ("robots", 0, "route", "*", "end_s"),
    ("robots", 1, "route", "*", "move", "path"),
    ("robots", 1, "route", "*", "move", "length_m"),
    ("robots", 1, "route", "*", "move", "time_s"),
    ("metrics", "makespan_s"),
    ("metrics", "zones"),
]


def resolve(plan: Plan, pattern: tuple[Any, ...], pick: int) -> tuple[Any, ...]:
    """``pattern`` with each "*" replaced by an index chosen from ``pick``."""
    node: Any = plan
    out: list[Any] = []
    for key in pattern:
        if key == "*":
            key = pick % len(node)
        out.append(key)
        node = node[key]
    return tuple(out)


@SETTINGS
@given(
    st.data(),
    st.sampled_from([float("nan"), float("inf"), -float("inf")]),
)
def test_a_non_finite_number_anywhere_is_reported(good: GoodPlan, data: Any, bad: float) -> None:
    plan = copy.deepcopy(good.data)
    numbers = [p for p, v in leaves(plan) if isinstance(v, float | int) and not isinstance(v, bool)]
    place = data.draw(st.sampled_from(numbers))
    put(plan, place, bad)
    found = report(good, plan)
    assert any(f.kind == "number" for f in found), place


@SETTINGS
@given(st.sampled_from(REQUIRED), st.integers(0, 10_000), st.booleans())
def test_a_missing_or_mistyped_key_is_reported(
    good: GoodPlan, pattern: tuple[Any, ...], pick: int, delete: bool
) -> None:
    plan = copy.deepcopy(good.data)
    place = resolve(plan, pattern, pick)
    if delete:
        node: Any = plan
        for key in place[:-1]:
            node = node[key]
        del node[place[-1]]
    else:
        old = plan
        for key in place:
            old = old[key]
        put(plan, place, {"a": 1} if isinstance(old, str | list) else "x")
    found = report(good, plan)
    assert found and {f.kind for f in found} <= {"format", "number"}, (place, found)


@SETTINGS
@given(st.integers(0, 10_000), st.floats(0.001, 2.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_an_apple_moved_beyond_reach_is_reported(
    good: GoodPlan, pick: int, beyond: float, uy: float, uz: float
) -> None:
    plan = copy.deepcopy(good.data)
    r, i, k = picks(plan)[pick % len(picks(plan))]
    step = plan["robots"][r]["route"][i]
    apple = next(a for a in plan["apples"] if a["id"] == step["picks"][k])
    zone = next(z for z in plan["zones"] if z["id"] == step["zone"])
    u = np.array([1.0, uy, uz]) / np.linalg.norm([1.0, uy, uz])
    apple["xyz"] = (
        np.asarray(zone["center"]) + u * (plan["robots"][r]["reach_m"] + beyond)
    ).tolist()
    found = report(good, plan)
    assert any(f.kind == "reach" and f.where == apple["id"] for f in found)


@SETTINGS
@given(st.integers(0, 10_000), st.tuples(*[st.floats(-0.5, 0.5)] * 3))
def test_a_move_not_starting_at_the_previous_centre_is_reported(
    good: GoodPlan, which: int, offset: tuple[float, float, float]
) -> None:
    plan = copy.deepcopy(good.data)
    steps = [(r, i) for r, robot in enumerate(plan["robots"]) for i in range(len(robot["route"]))]
    r, i = steps[which % len(steps)]
    d = np.asarray(offset)
    if np.linalg.norm(d) < 1e-3:
        d = np.array([0.0, 0.0, 0.01])
    path = plan["robots"][r]["route"][i]["move"]["path"]
    path[0] = (np.asarray(path[0]) + d).tolist()
    found = report(good, plan)
    assert any(f.kind == "move" and f.where.startswith(f"r{r} step {i} ") for f in found)


@SETTINGS
@given(st.integers(0, 10_000), st.floats(0.001, 100.0), st.booleans())
def test_time_going_backwards_is_reported(
    good: GoodPlan, which: int, back_s: float, before_previous: bool
) -> None:
    plan = copy.deepcopy(good.data)
    steps = [(r, i) for r, robot in enumerate(plan["robots"]) for i in range(len(robot["route"]))]
    r, i = steps[which % len(steps)]
    step = plan["robots"][r]["route"][i]
    if before_previous and i > 0:
        step["start_s"] = plan["robots"][r]["route"][i - 1]["end_s"] - back_s
    else:
        step["end_s"] = step["start_s"] - back_s
    found = report(good, plan)
    assert any(f.kind == "timing" for f in found)


@SETTINGS
@given(st.integers(0, 10_000), st.integers(0, 10_000), st.booleans())
def test_a_duplicate_apple_is_reported(good: GoodPlan, a: int, b: int, as_pick: bool) -> None:
    plan = copy.deepcopy(good.data)
    if as_pick:  # an apple picked a second time in another (or the same) step
        all_picks = picks(plan)
        r, i, k = all_picks[a % len(all_picks)]
        r2, i2, _ = all_picks[b % len(all_picks)]
        apple = plan["robots"][r]["route"][i]["picks"][k]
        plan["robots"][r2]["route"][i2]["picks"].append(apple)
    else:  # the apple list holds an apple twice
        plan["apples"].insert(b % len(plan["apples"]), copy.deepcopy(plan["apples"][a % 60]))
        apple = None
    found = report(good, plan)
    assert any(f.kind in ("coverage", "format") for f in found)
    if apple is not None:
        assert any(f.kind == "coverage" and f.where == apple for f in found)


@settings(SETTINGS, max_examples=15)
@given(st.integers(0, 1), st.floats(0.0, 500.0))
def test_consistent_delays_stay_clean(good: GoodPlan, robot: int, dt_s: float) -> None:
    """The other side: a wait added consistently breaks no rule."""
    plan = copy.deepcopy(good.data)
    delay(plan, robot, len(plan["robots"][robot]["route"]) - 1, dt_s)
    assert report(good, plan) == []
