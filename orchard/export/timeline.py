"""A written plan as motion over plan time, for the exporters.

:func:`read_timeline` reads a plan folder (``plan.json`` through
:mod:`orchard.plan_reader`, checked to the validator's level) and times every
part of every route step the way the plan's times are made
(``docs/plan-format.md``): the move takes ``move.time_s`` from ``start_s``, its
driven part (the stretch between the previous and this step's base) at
``drive_speed_m_s``, the rest at ``shoulder_speed_m_s``; then the robot settles for
its ``setup_s`` (per zone; 0 in plans without it); then the arm tip goes
shoulder -> apples in pick order -> shoulder at ``arm_speed_m_s`` and spends
``pick_s`` at each apple, stretched or shrunk to end exactly at ``end_s``. An apple is
gone from its tree once its ``pick_s`` is over. A gap before a step's ``start_s`` is a
wait. Positions between these moments are piecewise linear (:func:`at`).

A continuation plan (``parent`` and ``done``, from ``orchard replan``) keeps its
``done`` apples here as :class:`DoneApple`: the past, drawn greyed out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from orchard.errors import InputError
from orchard.plan_reader import PLAN_FILE, plan_ground, read_plan, require_structure
from orchard.world.ground import Ground

_SAME_M = 1e-6  # two plan points this close are the same point (plans keep 9 decimals)


@dataclass(frozen=True)
class Pick:
    """One apple picked: the arm tip reaches it at ``reach_s``, it is gone at ``done_s``."""

    apple: str
    xyz: np.ndarray
    reach_s: float
    done_s: float


@dataclass(frozen=True)
class Step:
    """One route step, timed. ``vertex_s[i]`` is when the shoulder is at ``path[i]``;
    ``drive`` marks the path segments driven by the base; ``wait_s`` the wait before it."""

    index: int
    zone: str
    unit: str
    status: str
    base_xy: np.ndarray
    path: np.ndarray
    vertex_s: np.ndarray
    drive: np.ndarray
    start_s: float
    move_end_s: float
    end_s: float
    wait_s: float
    picks: tuple[Pick, ...]

    @property
    def center(self) -> np.ndarray:
        return self.path[-1]


@dataclass(frozen=True)
class Knots:
    """A piecewise-linear trajectory: ``xyz[i]`` at ``t_s[i]`` (non-decreasing)."""

    t_s: np.ndarray
    xyz: np.ndarray


@dataclass(frozen=True)
class RobotTimeline:
    id: str
    model: str
    depot: np.ndarray
    shoulder_radius_m: float
    steps: tuple[Step, ...]
    finish_s: float
    shoulder: Knots
    base: Knots  # on the ground (z = 0, or the plan's ground)
    tip: Knots  # the arm tip; at the shoulder when the arm is not working
    waits: tuple[tuple[float, float], ...]  # (from_s, to_s)

    @property
    def picks(self) -> tuple[Pick, ...]:
        return tuple(p for s in self.steps for p in s.picks)


@dataclass(frozen=True)
class Apple:
    id: str
    tree: str
    xyz: np.ndarray
    radius_m: float


@dataclass(frozen=True)
class Zone:
    id: str
    tree: str
    center: np.ndarray
    apples: tuple[str, ...]


@dataclass(frozen=True)
class DoneApple:
    """An apple of a continuation's past: ``event`` is ``picked`` or ``missing``."""

    apple: str
    robot: str
    t_s: float
    event: str


@dataclass(frozen=True)
class PlanTimeline:
    folder: Path
    name: str
    makespan_s: float
    apples: Mapping[str, Apple]
    zones: tuple[Zone, ...]
    robots: tuple[RobotTimeline, ...]
    unreachable: tuple[str, ...]
    done: tuple[DoneApple, ...]
    at_s: float | None  # a continuation's start (its parent's time), None for a first plan

    @property
    def continuation(self) -> bool:
        return self.at_s is not None


def at(knots: Knots, t_s: np.ndarray | float) -> np.ndarray:
    """Positions of a trajectory at the given times (held before the first and after the
    last knot)."""
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    return np.column_stack([np.interp(t, knots.t_s, knots.xyz[:, k]) for k in range(3)])


def sample_times(
    robot: RobotTimeline, end_s: float, every_s: float, *, while_working: bool = True
) -> np.ndarray:
    """Every knot time of the robot plus a regular grid of ``every_s`` while it moves (and,
    with ``while_working``, while its arm works), never while it waits or after it has
    finished, up to ``end_s``; sorted, unique."""
    grids = [np.array([0.0, end_s]), robot.shoulder.t_s, robot.base.t_s]
    if while_working:
        grids.append(robot.tip.t_s)
    for step in robot.steps:
        stop = step.end_s if while_working else step.move_end_s
        n = int(np.ceil((stop - step.start_s) / every_s))
        grids.append(np.linspace(step.start_s, stop, max(n, 1) + 1))
    t = np.unique(np.concatenate(grids))
    return t[(t >= 0.0) & (t <= end_s)]


# --- reading ---------------------------------------------------------------------------


def read_timeline(plan_dir: str | Path) -> PlanTimeline:
    """The timed plan of a plan folder; one-line :class:`InputError` on a bad plan."""
    folder = Path(plan_dir)
    if not folder.is_dir():
        raise InputError("no such plan folder", folder)
    plan = read_plan(folder)
    source = folder / PLAN_FILE
    try:
        require_structure(plan, full=True)
    except InputError as exc:
        raise InputError(exc.problem, source) from None
    apples = {
        a["id"]: Apple(
            a["id"],
            str(a.get("tree", "")),
            np.asarray(a["xyz"], dtype=np.float64),
            float(a.get("radius_m", 0.04)),
        )
        for a in plan["apples"]
    }
    zones = tuple(
        Zone(z["id"], z["tree"], np.asarray(z["center"], dtype=np.float64), tuple(z["apples"]))
        for z in plan["zones"]
    )
    zone_ids = {z.id for z in zones}
    done, at_s = _past(plan, apples, source)
    ground = plan_ground(plan)
    robots = tuple(
        _on_ground(_robot(r, apples, zone_ids, at_s or 0.0, source), ground) for r in plan["robots"]
    )
    makespan = float(plan["metrics"]["makespan_s"])
    return PlanTimeline(
        folder=folder,
        name=str(plan["world"].get("name", folder.name)),
        makespan_s=max([makespan, *(r.finish_s for r in robots)]),
        apples=apples,
        zones=zones,
        robots=robots,
        unreachable=tuple(u["apple"] for u in plan["unreachable"] if u["apple"] in apples),
        done=done,
        at_s=at_s,
    )


def _on_ground(robot: RobotTimeline, ground: Ground) -> RobotTimeline:
    """The robot with its base on the plan's ground (built at z = 0)."""
    if ground.is_flat:
        return robot
    xyz = robot.base.xyz.copy()
    xyz[:, 2] = ground.heights_m(xyz)
    return replace(robot, base=Knots(robot.base.t_s, xyz))


def _past(
    plan: Mapping[str, Any], apples: Mapping[str, Apple], source: Path
) -> tuple[tuple[DoneApple, ...], float | None]:
    if "parent" not in plan and "done" not in plan:
        return (), None
    parent, done = plan.get("parent"), plan.get("done", [])
    at_s = parent.get("at_s") if isinstance(parent, dict) else None
    if not isinstance(at_s, int | float) or isinstance(at_s, bool) or at_s < 0:
        raise InputError("a continuation plan needs parent.at_s, a time >= 0", source)
    if not isinstance(done, list):
        raise InputError("'done' must be a list", source)
    out = []
    for i, d in enumerate(done):
        ok = (
            isinstance(d, dict)
            and d.get("apple") in apples
            and isinstance(d.get("t_s"), int | float)
        )
        if not ok or d.get("event") not in ("picked", "missing"):
            raise InputError(f"done[{i}] must name a plan apple, a t_s and picked/missing", source)
        out.append(DoneApple(d["apple"], str(d.get("robot", "")), float(d["t_s"]), d["event"]))
    return tuple(out), float(at_s)


def _robot(
    r: Mapping[str, Any],
    apples: Mapping[str, Apple],
    zone_ids: set[str],
    clock: float,
    source: Path,
) -> RobotTimeline:
    depot = np.asarray(r["depot"], dtype=np.float64)
    speeds = (float(r["shoulder_speed_m_s"]), float(r["drive_speed_m_s"]))
    arm = (float(r["arm_speed_m_s"]), float(r["pick_s"]))
    shoulder_here, base_here = depot, depot[:2]
    steps: list[Step] = []
    for i, s in enumerate(r["route"]):
        where = f"robots {r['id']} step {i}"
        if s["zone"] not in zone_ids:
            raise InputError(f"{where}: unknown zone {s['zone']!r}", source)
        unknown = [a for a in s["picks"] if a not in apples]
        if unknown:
            raise InputError(f"{where}: unknown apple {unknown[0]!r}", source)
        start, end = float(s["start_s"]), float(s["end_s"])
        if start < clock - 1e-6 or end < start:
            raise InputError(f"{where}: times go backwards ({start} .. {end})", source)
        base_xy = np.asarray(s.get("base", base_here)[:2], dtype=np.float64)
        step = _step(i, s, start, end, clock, shoulder_here, base_here, base_xy, speeds, arm)
        step_apples = [apples[a].xyz for a in s["picks"]]
        setup_s = float(r.get("setup_s", 0.0))  # per zone; older plans have none
        step = _with_picks(step, s["picks"], step_apples, arm, setup_s)
        steps.append(step)
        clock, shoulder_here, base_here = end, step.center, base_xy
    shoulder, base, tip = _knots(depot, steps)
    waits = tuple((s.start_s - s.wait_s, s.start_s) for s in steps if s.wait_s > 1e-9)
    return RobotTimeline(
        id=r["id"],
        model=str(r["model"]),
        depot=depot,
        shoulder_radius_m=float(r["shoulder_radius_m"]),
        steps=tuple(steps),
        finish_s=float(r["finish_s"]),
        shoulder=shoulder,
        base=base,
        tip=tip,
        waits=waits,
    )


def _drive_segments(path: np.ndarray, from_xy: np.ndarray, to_xy: np.ndarray) -> np.ndarray:
    """Which segments of a move's path the base drives: from the last vertex above the
    previous base to the last vertex above the new base (none when they are the same)."""
    drive = np.zeros(len(path) - 1, dtype=bool)
    if np.linalg.norm(from_xy - to_xy) <= _SAME_M:
        return drive
    xy = path[:, :2]
    at_from = np.flatnonzero(np.linalg.norm(xy - from_xy, axis=1) <= _SAME_M)
    at_to = np.flatnonzero(np.linalg.norm(xy - to_xy, axis=1) <= _SAME_M)
    if len(at_from) and len(at_to) and at_from[0] < at_to[-1]:
        drive[at_from[0] : at_to[-1]] = True
    return drive


def _step(
    i: int,
    s: Mapping[str, Any],
    start: float,
    end: float,
    clock: float,
    shoulder_here: np.ndarray,
    base_here: np.ndarray,
    base_xy: np.ndarray,
    speeds: tuple[float, float],
    arm: tuple[float, float],
) -> Step:
    move = s["move"]
    path = np.asarray(move["path"], dtype=np.float64).reshape(-1, 3)
    if len(path) == 1:
        path = np.vstack([path, path])
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    drive = _drive_segments(path, base_here, base_xy)
    raw = np.where(drive, seg / speeds[1], seg / speeds[0])
    move_s = min(float(move["time_s"]), end - start)
    scale = move_s / raw.sum() if raw.sum() > 0 else 0.0
    vertex_s = start + np.concatenate([[0.0], np.cumsum(raw * scale)])
    if raw.sum() <= 0:
        vertex_s = np.full(len(path), start)
    return Step(
        index=i,
        zone=s["zone"],
        unit=str(s.get("unit", "")),
        status=str(move.get("status", "straight")),
        base_xy=base_xy,
        path=path,
        vertex_s=vertex_s,
        drive=drive,
        start_s=start,
        move_end_s=start + move_s,
        end_s=end,
        wait_s=max(0.0, start - clock),
        picks=(),
    )


def _with_picks(
    step: Step,
    ids: Sequence[str],
    xyz: Sequence[np.ndarray],
    arm: tuple[float, float],
    setup_s: float = 0.0,
) -> Step:
    """The step's picks, after the robot's setup at the zone (``setup_s``)."""
    if not ids:
        return step
    c = step.center
    stops = np.vstack([c, *xyz, c])
    legs = np.linalg.norm(np.diff(stops, axis=0), axis=1) / arm[0]
    begin = min(step.move_end_s + max(setup_s, 0.0), step.end_s)
    work = step.end_s - begin
    raw = legs.sum() + len(ids) * arm[1]
    scale = work / raw if raw > 0 else 0.0
    picks, t = [], begin
    for k, apple in enumerate(ids):
        t += legs[k] * scale
        reach = t
        t += arm[1] * scale
        picks.append(Pick(apple, np.asarray(xyz[k]), reach, t))
    return replace(step, picks=tuple(picks))


def _knots(depot: np.ndarray, steps: Sequence[Step]) -> tuple[Knots, Knots, Knots]:
    sh_t, sh_p = [0.0], [depot]
    ba_t, ba_p = [0.0], [np.array([depot[0], depot[1], 0.0])]
    tip_t, tip_p = [0.0], [depot]
    base_here = ba_p[0]
    for s in steps:
        sh_t += [s.start_s, *s.vertex_s, s.end_s]
        sh_p += [s.path[0], *s.path, s.center]
        tip_t += [s.start_s, *s.vertex_s]
        tip_p += [s.path[0], *s.path]
        for p in s.picks:
            tip_t += [p.reach_s, p.done_s]
            tip_p += [p.xyz, p.xyz]
        tip_t.append(s.end_s)
        tip_p.append(s.center)
        new_base = np.array([s.base_xy[0], s.base_xy[1], 0.0])
        driven = np.flatnonzero(s.drive)
        if len(driven):
            a, b = int(driven[0]), int(driven[-1]) + 1
            ba_t += [s.vertex_s[a], *s.vertex_s[a : b + 1]]
            ba_p += [base_here, *(np.array([p[0], p[1], 0.0]) for p in s.path[a : b + 1])]
        elif np.linalg.norm(new_base - base_here) > _SAME_M:
            ba_t += [s.start_s, s.move_end_s]  # no drive found in the path: glide
            ba_p += [base_here, new_base]
        ba_t.append(s.end_s)
        ba_p.append(new_base)
        base_here = new_base
    return (
        Knots(np.asarray(sh_t), np.asarray(sh_p)),
        Knots(np.asarray(ba_t), np.asarray(ba_p)),
        Knots(np.asarray(tip_t), np.asarray(tip_p)),
    )
