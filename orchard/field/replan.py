"""The continuation plan: from a written plan, its field events and a time T, the plan from T on.

Apples picked or missing by T are done. Every other apple of the plan, and every
apple found by T, is planned again: the trees with an apple event by T are zoned
again over their remaining apples (the tree stage, :func:`orchard.plan.pipeline.plan_trees`),
the others keep their zones and moves (:mod:`orchard.field.kept`); then the fleet
split runs again over all remaining work (:func:`orchard.plan.fleet_stage.fleet_routes`)
with each robot starting where it stands at T (:mod:`orchard.field.state`), from T
or from its ``up``. A robot down for good gets no route.

The result is an ordinary ``orchard-plan/1`` plan with ``parent`` and ``done``
(docs/plan-format.md). Same plan, events, T and seed: the same bytes.
"""

from __future__ import annotations

import copy
import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from orchard.catalog import catalog_dir
from orchard.digest import file_sha256
from orchard.engine.local import Engine
from orchard.errors import InputError
from orchard.field.events import Event, PlanIds, events_lines, parse_events
from orchard.field.kept import kept_tree, zone_places
from orchard.field.patch import patched_tree
from orchard.field.state import FieldState, field_state
from orchard.fleet import load_robot
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.fleet_stage import RobotStart, fleet_routes
from orchard.plan.metrics import plan_metrics
from orchard.plan.pipeline import plan_trees
from orchard.plan.planfile import _r, plan_to_dict
from orchard.plan.results import Plan, RobotRoute, TreePlan
from orchard.plan.tasks import tree_tasks
from orchard.plan.world_frame import in_world_frame
from orchard.plan_reader import PLAN_FILE, read_plan, require_structure
from orchard.world import load_world
from orchard.world.frame import RowFrame, in_world, row_frame_world
from orchard.world.tree import Tree, World

APPLE_TOL_M = 1e-6
EVENTS_FILE = "events.jsonl"
REZONE = ("quick", "changed", "all")
DEFAULT_RADIUS_M = 0.04  # a found apple on a tree with no apple radius to copy
FIGURES = ("reach_m", "shoulder_speed_m_s", "drive_speed_m_s", "arm_speed_m_s", "pick_s")


@dataclass(frozen=True, eq=False)
class Continuation:
    """A continuation plan as ``plan.json`` data, and the inputs' bytes kept beside it."""

    data: dict[str, Any]
    events_text: str
    state: FieldState
    rezoned: tuple[str, ...]  # trees zoned again
    kept: tuple[str, ...]  # trees that kept their zones
    patched: tuple[str, ...] = ()  # trees whose leftovers kept their zones


def _catalog(kind: str, name: str) -> str | Path:
    """The catalog entry ``name`` (a plan names its world and robot model by name), not a
    file of that name in the current folder."""
    path = catalog_dir(kind) / f"{name}.toml"
    if "/" in name or not path.is_file():
        raise InputError(
            f"the plan's {kind[:-1]} {name!r} is not in the catalog; "
            f"give it with --{kind[:-1]} FILE.toml"
        )
    return path


def _check_world(world: World, plan: Mapping[str, Any], name: str) -> None:
    """Every apple of the world must be in the plan, at the same place."""
    xyz = {str(a["id"]): a["xyz"] for a in plan["apples"]}
    for tree in world.trees:
        for i, p in enumerate(tree.apple_xyz):
            aid = f"{tree.id}-a{i}"
            there = xyz.get(aid)
            if there is None or float(np.abs(np.asarray(there) - p).max()) > APPLE_TOL_M:
                raise InputError(
                    f"world {name!r} does not match the plan (apple {aid}); "
                    "give the world the plan was made for with --world"
                )


def _in_frame(plan: Mapping[str, Any], frame: RowFrame) -> dict[str, Any]:
    """The plan's points (apples, zone centres, depots, lead-ins, paths, bases' stands,
    trees' bases) in the rows' frame; everything else as it is."""

    def turned(p: Any) -> list[Any]:
        return frame.to_frame(np.asarray(p, dtype=np.float64)).tolist()

    out = copy.deepcopy(dict(plan))
    for a in out["apples"]:
        a["xyz"] = turned(a["xyz"])
    for z in out["zones"]:
        z["center"] = turned(z["center"])
    for t in out["world"].get("tree_list", []):
        t["base"] = turned(t["base"])
    for robot in out["robots"]:
        robot["depot"] = turned(robot["depot"])
        if "lead_in" in robot:
            robot["lead_in"] = turned(robot["lead_in"])
        for step in robot["route"]:
            step["move"]["path"] = turned(step["move"]["path"])
            for key in ("base", "access"):
                if key in step:
                    step[key] = turned(step[key])
    return out


def _event_in_frame(e: Event, frame: RowFrame) -> Event:
    if e.xyz is None:
        return e
    x, y, z = (float(v) for v in frame.to_frame(np.asarray(e.xyz, dtype=np.float64)))
    return replace(e, xyz=(x, y, z))


def _check_robot(robot: Robot, plan: Mapping[str, Any]) -> None:
    for entry in plan["robots"]:
        for key in FIGURES:
            if abs(float(entry[key]) - float(getattr(robot, key))) > 1e-9:
                raise InputError(
                    f"robot {robot.name!r}: {key} is {getattr(robot, key)!r} but the plan's "
                    f"{entry['id']} has {entry[key]!r}; give the plan's robot with --robot"
                )


def _remaining(
    plan: Mapping[str, Any], state: FieldState, world: World
) -> dict[str, list[tuple[str, np.ndarray, float]]]:
    """Per tree: (apple id, xyz, radius) of every apple still on it, plan order then found."""
    gone = {d.apple for d in state.done}
    out: dict[str, list[tuple[str, np.ndarray, float]]] = {t.id: [] for t in world.trees}
    median = {
        t.id: float(np.median(t.apple_radius_m)) if t.n_apples else DEFAULT_RADIUS_M
        for t in world.trees
    }
    for a in plan["apples"]:
        if a["id"] not in gone:
            radius = float(a.get("radius_m", median.get(a["tree"], DEFAULT_RADIUS_M)))
            out.setdefault(str(a["tree"]), []).append(
                (str(a["id"]), np.asarray(a["xyz"], dtype=np.float64), radius)
            )
    for e in state.found:
        if e.apple not in gone:
            assert e.xyz is not None and e.tree is not None and e.apple is not None
            out.setdefault(e.tree, []).append(
                (e.apple, np.asarray(e.xyz, dtype=np.float64), median.get(e.tree, DEFAULT_RADIUS_M))
            )
    return out


def _with_apples(tree: Tree, apples: Sequence[tuple[str, np.ndarray, float]]) -> Tree:
    xyz = np.array([p for _, p, _ in apples], dtype=np.float64).reshape(-1, 3)
    radius = np.array([r for _, _, r in apples], dtype=np.float64)
    return replace(tree, apple_xyz=xyz, apple_radius_m=radius)


NOBODY = "no robot can work: every robot is down for good"


def _nobody(tp: TreePlan) -> TreePlan:
    """``tp`` with every apple it would pick unreachable (no robot left)."""
    lost = [(a, NOBODY) for z in tp.zones for a in z.picks]
    gone = tuple(sorted([*tp.unreachable, *lost]))
    return replace(tp, zones=(), sides=(), unreachable=gone, zones_lower_bound=0)


def _rename(data: dict[str, Any], ids: Mapping[str, Sequence[str]]) -> None:
    """Apple names of the planner (``t3-a5``: index 5 of the tree's remaining apples)
    back to the field's ids."""

    def real(name: str) -> str:
        tree, _, index = name.rpartition("-a")
        return ids[tree][int(index)]

    for z in data["zones"]:
        z["apples"] = sorted(real(a) for a in z["apples"])
    for robot in data["robots"]:
        for step in robot["route"]:
            step["picks"] = [real(a) for a in step["picks"]]
    for u in data["unreachable"]:
        u["apple"] = real(u["apple"])


def _patched(
    plan: Mapping[str, Any],
    state: FieldState,
    world: World,
    robot: Robot,
    params: PlanParams,
    ids: Mapping[str, list[str]],
    remaining: Mapping[str, list[tuple[str, np.ndarray, float]]],
    where: Mapping[str, tuple[int, int]],
) -> dict[str, TreePlan]:
    """Changed trees re-zoned quickly (:mod:`orchard.field.patch`), where that works."""
    before = {str(d["apple"]) for d in plan.get("done", [])}
    found = {str(e.apple) for e in state.found}
    listed: dict[str, list[str]] = {}
    for a in plan["apples"]:
        if a["id"] not in before:
            listed.setdefault(str(a["tree"]), []).append(str(a["id"]))
    changed = [t for t in world.trees if t.id in state.changed_trees and ids[t.id]]
    # The wood around the trees with found apples (to check the arm's way to them).
    need = {t.id for t in changed if any(a in found for a in ids[t.id])}
    probe = replace(
        world, trees=tuple(t if t.id in need else _with_apples(t, []) for t in world.trees)
    )
    wood = {task.tree.id: task.wood for task in tree_tasks(probe, robot, params)}
    out: dict[str, TreePlan] = {}
    beta_m = float(plan["beta_m"])
    for tree in changed:
        old_ids = listed.get(tree.id, [])
        old = kept_tree(plan, tree.id, old_ids, robot, where)
        if old is None:
            continue
        new = [a for a in ids[tree.id] if a in found]
        apples = remaining[tree.id]
        got = patched_tree(
            old,
            old_ids,
            ids[tree.id],
            np.array([p for _, p, _ in apples]).reshape(-1, 3),
            np.array([r for _, _, r in apples]),
            new,
            wood.get(tree.id),
            robot,
            params,
            beta_m,
        )
        if got is not None:
            out[tree.id] = got
    return out


def continuation(
    plan_dir: str | Path,
    events_path: str | Path,
    at_s: float,
    *,
    world: str | World | None = None,
    robot_file: str | None = None,
    engine: Engine | None = None,
    rezone: str = "quick",
) -> Continuation:
    """The continuation of the plan in ``plan_dir`` from ``at_s`` (see the module docstring).

    ``world``: the plan's world (a catalog name, a TOML file or a :class:`World`);
    default: the catalog world the plan names. ``robot_file`` likewise for the robot.
    ``rezone``: ``"quick"``: a changed tree keeps its zones for the apples still on it
    and found apples join them (:mod:`orchard.field.patch`); it goes to the tree stage
    only when a found apple has no zone. ``"changed"``: every changed tree goes to the
    tree stage. ``"all"``: every tree with apples left does (planning the rest from
    scratch, robots where they stand)."""
    if rezone not in REZONE:
        raise InputError(f"rezone must be one of {', '.join(REZONE)}, got {rezone!r}")
    if not (np.isfinite(at_s) and 0 <= at_s <= 1e9):
        raise InputError(f"--at must be a time in seconds in 0..1e9, got {at_s!r}")
    plan = read_plan(plan_dir)
    require_structure(plan, full=True)
    lines = events_lines(events_path)
    events = given_events = parse_events(lines, PlanIds.of(plan), events_path)
    world_name = str(plan["world"]["name"]) if not isinstance(world, str) else world
    if isinstance(world, World):
        the_world = world
    else:
        the_world = load_world(world if world else _catalog("worlds", world_name))
    _check_world(the_world, plan, world_name)
    # rows not along x: replanned in their frame (the plan and the found apples turned
    # into it), the continuation turned back
    frame = the_world.frame
    given = plan
    if frame is not None:
        plan, events = _in_frame(plan, frame), [_event_in_frame(e, frame) for e in events]
        the_world = row_frame_world(the_world)
    state = field_state(plan, events, at_s)
    model = str(plan["robots"][0]["model"])
    robot = load_robot(robot_file if robot_file else _catalog("robots", model))
    _check_robot(robot, plan)
    params = PlanParams(
        beta_m=float(plan["beta_m"]),
        zoning=str(plan.get("zoning", "cover")),
        seed=int(plan.get("seed", 0)),
        fleet=len(plan["robots"]),
    )
    remaining = _remaining(plan, state, the_world)
    ids = {t: [a for a, _, _ in apples] for t, apples in remaining.items()}
    where = zone_places(plan)
    kept: dict[str, TreePlan] = {}
    for tree in the_world.trees:
        if rezone != "all" and tree.id not in state.changed_trees and ids[tree.id]:
            got = kept_tree(plan, tree.id, ids[tree.id], robot, where)
            if got is not None:
                kept[tree.id] = got
    patched = (
        _patched(plan, state, the_world, robot, params, ids, remaining, where)
        if rezone == "quick"
        else {}
    )
    kept.update(patched)
    staged = [t.id for t in the_world.trees if ids[t.id] and t.id not in kept]
    todo = set(staged)
    planning = replace(
        the_world,
        trees=tuple(
            _with_apples(t, remaining[t.id] if t.id in todo else []) for t in the_world.trees
        ),
    )
    fresh = {tp.tree: tp for tp in plan_trees(planning, robot, params, engine=engine)}
    trees = [
        kept.get(t.id) or fresh[t.id] for t in the_world.trees if t.id in kept or t.id in fresh
    ]
    starts = [
        RobotStart(r.id, r.lead_in, float(r.ready_s)) for r in state.robots if r.ready_s is not None
    ]
    routes: tuple[RobotRoute, ...] = ()
    bound = 0.0
    if not starts:  # every robot down for good: nothing more is picked today
        trees = [_nobody(tp) for tp in trees]
    else:
        routes, bound = fleet_routes(planning, robot, params, trees, starts=starts)
    by_id = {r.id: r for r in routes}
    all_routes = tuple(
        by_id.get(r.id) or RobotRoute(r.id, r.lead_in[0].copy(), (), at_s) for r in state.robots
    )
    # a robot with no step left finishes at T: the time it comes back up is no work
    all_routes = tuple(replace(r, finish_s=at_s) if not r.steps else r for r in all_routes)
    metrics = plan_metrics(trees, all_routes, at_s + bound if routes else at_s)
    ready = {r.id: (r.ready_s if r.ready_s is not None else at_s) for r in state.robots}
    wait_s = sum(
        r.steps[0].start_s
        - ready[r.id]
        + sum(b.start_s - a.end_s for a, b in zip(r.steps[:-1], r.steps[1:], strict=True))
        for r in all_routes
        if r.steps
    )
    metrics = replace(metrics, wait_s=wait_s)
    made = Plan(planning, robot, params, float(plan["beta_m"]), tuple(trees), all_routes, metrics)
    digest = plan.get("obstacles_sha256")  # the parent's obstacle file is copied byte for byte
    data = plan_to_dict(
        made if frame is None else in_world_frame(replace(made, world=in_world(planning, frame))),
        obstacles_sha256=None if digest is None else str(digest),
    )
    _rename(data, ids)
    radius_of = {a: r for apples in remaining.values() for a, _, r in apples}
    given_xyz = {e.apple: e.xyz for e in given_events if e.event == "found"}
    data["apples"] = [dict(a) for a in given["apples"]] + [
        {
            "id": e.apple,
            "tree": e.tree,
            "xyz": [_r(v) for v in (given_xyz.get(e.apple) or ())],
            "radius_m": _r(radius_of.get(str(e.apple), DEFAULT_RADIUS_M)),
        }
        for e in state.found
    ]
    data["world"]["apples"] = len(data["apples"])
    at = {r.id: r for r in state.robots}
    for entry in data["robots"]:
        here = at[entry["id"]]
        lead_in = np.asarray(here.lead_in, dtype=np.float64).reshape(-1, 3)
        if frame is not None:
            lead_in = frame.to_world(lead_in)
        entry["lead_in"] = [[_r(v) for v in p] for p in lead_in]
        for d0, d1 in here.down_s:
            if d0 <= at_s:  # down at T: so it stays in the next continuation
                entry["down"] = [_r(d0), None if d1 is None else _r(d1)]
    data["parent"] = {
        "plan_sha256": file_sha256(Path(plan_dir) / PLAN_FILE),
        "at_s": _r(at_s),
        "events_sha256": hashlib.sha256(events_bytes(lines)).hexdigest(),
        "folder": Path(plan_dir).resolve().name,
        "inherited_done": len(plan.get("done", [])),
    }
    data["done"] = [d.as_json() for d in state.done]
    return Continuation(
        data,
        events_bytes(lines).decode("utf-8"),
        state,
        tuple(staged),
        tuple(sorted(set(kept) - set(patched))),
        tuple(sorted(patched)),
    )


def events_bytes(lines: Sequence[str]) -> bytes:
    """The events file as the continuation keeps it (``events.jsonl`` beside plan.json)."""
    return "".join(line + "\n" for line in lines).encode("utf-8")


__all__ = ["Continuation", "Event", "continuation"]
