"""The field at time T: what is done, what was found, where each robot is and when it can work.

Read from a plan dict (``plan.json``) and its events, nothing else:

- **done**: the parent's ``done`` (a continuation's) plus every ``picked`` or
  ``missing`` event up to T;
- **found**: every ``found`` event up to T (new apples to plan);
- **changed trees**: trees with an apple event up to T (their zones are stale);
- **robots**: a robot stands at the centre of the zone of its last apple event
  (``picked``, ``failed``, ``missing``) up to T, or where the plan started it when
  it has none. Its way out (``lead_in``) retraces the moves that brought it into
  its tree side, back to the side's access point in the aisle, so it is as free of
  wood as the plan's own moves. It may move from T, or from its first ``up`` after
  T when it is down at T (``ready_s`` None: down for good).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from orchard.errors import InputError
from orchard.field.events import DONE_KINDS, Event, plan_down

XY_TOL_M = 1e-6


@dataclass(frozen=True)
class Done:
    """An apple off the tree: picked, or found missing."""

    apple: str
    robot: str
    t_s: float
    event: str

    def as_json(self) -> dict[str, Any]:
        return {"apple": self.apple, "robot": self.robot, "t_s": self.t_s, "event": self.event}


@dataclass(frozen=True, eq=False)
class RobotAt:
    """Where robot ``id`` is at T and when it can move (None: not again today)."""

    id: str
    lead_in: np.ndarray  # (p, 3): from the shoulder's position to its base's aisle point
    ready_s: float | None
    down_s: tuple[tuple[float, float | None], ...]  # (down, up) intervals touching T or later


@dataclass(frozen=True, eq=False)
class FieldState:
    at_s: float
    done: tuple[Done, ...]
    found: tuple[Event, ...]
    changed_trees: frozenset[str]
    robots: tuple[RobotAt, ...]
    touched: frozenset[str] = frozenset()  # apples with an event up to T


def _points(path: Any) -> np.ndarray:
    return np.asarray(path, dtype=np.float64).reshape(-1, 3)


def unit_access(step: Mapping[str, Any], path: np.ndarray) -> Any:
    """The (x, y) of the access point of the unit whose first step is ``step``: its
    ``access`` when the base follows the shoulder along the side, else its ``base``."""
    return step.get("access", step.get("base", path[0][:2]))


def entry_start(path: np.ndarray, base_xy: np.ndarray) -> int:
    """Index where a unit's first step enters the tree side: the start of the last run
    of waypoints standing on the base's (x, y) (the aisle access point)."""
    on = np.linalg.norm(path[:, :2] - base_xy[None, :2], axis=1) <= XY_TOL_M
    idx = np.flatnonzero(on)
    if not len(idx):
        return 0
    i = int(idx[-1])
    while i > 0 and on[i - 1]:
        i -= 1
    return i


def retrace(route: Sequence[Mapping[str, Any]], k: int) -> np.ndarray:
    """The way from step ``k``'s zone centre back out to its unit's access point: the
    moves since the unit's first step, reversed."""
    unit = route[k].get("unit")
    j0 = k
    while j0 > 0 and unit is not None and route[j0 - 1].get("unit") == unit:
        j0 -= 1
    first = _points(route[j0]["move"]["path"])
    base = np.asarray(unit_access(route[j0], first), dtype=np.float64)
    parts = [first[entry_start(first, base) :]]
    parts += [_points(route[j]["move"]["path"]) for j in range(j0 + 1, k + 1)]
    return np.vstack(parts)[::-1].copy()


def _robot_at(robot: Mapping[str, Any], events: Sequence[Event], at_s: float) -> RobotAt:
    rid = str(robot["id"])
    route = robot["route"]
    mine = [e for e in events if e.robot == rid]
    past = [e for e in mine if e.t_s <= at_s]
    last = next((e for e in reversed(past) if e.event in ("picked", "failed", "missing")), None)
    if last is None:
        lead = _points(robot.get("lead_in", [robot["depot"]]))
    else:
        k = next((i for i, s in enumerate(route) if last.apple in s["picks"]), None)
        if k is None:
            raise InputError(
                f"line {last.line}: robot {rid!r} reports apple {last.apple!r}, which is not "
                "on its route, so where it stands is unknown"
            )
        lead = retrace(route, k)
    held = plan_down(robot)
    intervals: list[tuple[float, float | None]] = [] if held is None else [held]
    for e in mine:
        if e.event == "down":
            intervals.append((e.t_s, None))
        elif e.event == "up" and intervals and intervals[-1][1] is None:
            intervals[-1] = (intervals[-1][0], e.t_s)
    ready: float | None = at_s
    for down, up in intervals:
        if down <= at_s and (up is None or up > at_s):
            ready = up
    touching = tuple((d, u) for d, u in intervals if u is None or u > at_s)
    return RobotAt(rid, lead, ready, touching)


def field_state(plan: Mapping[str, Any], events: Sequence[Event], at_s: float) -> FieldState:
    """The state of the field at ``at_s`` (see the module docstring)."""
    start = float(plan.get("parent", {}).get("at_s", 0.0))
    if at_s < start:
        raise InputError(f"--at {at_s:g} s is before the plan starts ({start:g} s)")
    done = [
        Done(str(d["apple"]), str(d["robot"]), float(d["t_s"]), str(d["event"]))
        for d in plan.get("done", [])
    ]
    found = []
    changed: set[str] = set()
    touched: set[str] = set()
    tree_of = {str(a["id"]): str(a["tree"]) for a in plan["apples"]}
    for e in events:
        if e.t_s > at_s:
            break
        if e.event == "found":
            found.append(e)
            tree_of[str(e.apple)] = str(e.tree)
        if e.apple is not None:
            changed.add(tree_of[e.apple])
            touched.add(e.apple)
        if e.event in DONE_KINDS:
            done.append(Done(str(e.apple), e.robot, e.t_s, e.event))
    robots = tuple(_robot_at(r, events, at_s) for r in plan["robots"])
    return FieldState(
        at_s, tuple(done), tuple(found), frozenset(changed), robots, frozenset(touched)
    )
