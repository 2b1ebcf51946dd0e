"""The plan file: ``plan.json`` in the format of docs/plan-format.md (see ``folder`` for
the atomic write of the output folder).

Floats are rounded to nanometres / nanoseconds (9 decimals) so that the text is
stable; the same plan object always gives the same bytes.

:func:`write_plan_json` writes the file in one pass: the long lists (apples, zones,
route steps, unreachable apples) are generated item by item and written as they
come, so neither the whole plan as a dict nor its whole text is ever in memory.
The bytes are those of ``json.dumps(plan_to_dict(plan), indent=1)`` plus a newline
(:func:`dumps_plan`), which :func:`plan_to_dict` still builds for callers that
want the data.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict
from json.encoder import encode_basestring_ascii as _string  # json.dumps's own (C)
from pathlib import Path
from typing import IO, Any

import numpy as np

from orchard.plan.results import Plan, RobotRoute
from orchard.reach.approach import arm_sweep
from orchard.world.export import wood_counts
from orchard.world.tree import Row, World

FORMAT = "orchard-plan/1"
OBSTACLES_FILE = "obstacles.ply"
WRITE_CHUNK_CHARS = 1 << 20  # text gathered before each write to the file
BATCH_ITEMS = 256  # items of a long list encoded together


class _Lazy:
    """A JSON list produced item by item when written (``make()`` returns the items)."""

    def __init__(self, make: Callable[[], Iterable[Any]]) -> None:
        self.make = make


class _Deferred:
    """A JSON value asked for only when it is written (``make()`` returns it)."""

    def __init__(self, make: Callable[[], Any]) -> None:
        self.make = make


# the obstacle file's digest, or a function giving it once the file is written
Digest = str | Callable[[], str]


def _r(x: float) -> float:
    """``x`` rounded to 9 decimals (Python's correctly rounded ``round``), -0.0 as 0.0."""
    return round(float(x), 9) or 0.0


def _rounded(values: list[float]) -> list[float]:
    """:func:`_r` of each of ``values`` (plain floats)."""
    return [round(v, 9) or 0.0 for v in values]


def _xyz(p: np.ndarray) -> list[float]:
    return _rounded(np.asarray(p, dtype=np.float64).reshape(-1).tolist())


def _steps(route: RobotRoute) -> Iterator[dict[str, Any]]:
    for s in route.steps:
        yield {
            "zone": s.zone,
            "unit": s.unit,
            "base": _xyz(s.base_xy),
            **({} if s.access_xy is None else {"access": _xyz(s.access_xy)}),
            "move": {
                "path": [_xyz(p) for p in s.move.path],
                "length_m": _r(s.move.length_m),
                "time_s": _r(s.move_s),
                "shoulder_m": _r(s.shoulder_m),
                "drive_m": _r(s.drive_m),
                "status": s.move.status,
            },
            "picks": list(s.picks),
            "arm_m": _r(s.arm_m),
            "start_s": _r(s.start_s),
            "end_s": _r(s.end_s),
        }


def _route(route: RobotRoute, plan: Plan, lazy: bool) -> dict[str, Any]:
    robot = plan.robot
    return {
        "id": route.id,
        "model": robot.name,
        "depot": _xyz(route.depot),
        "reach_m": _r(robot.reach_m),
        "arm_radius_m": _r(robot.arm_radius_m),
        "arm_clearance_m": _r(robot.arm_clearance_m),
        "stem_allowance_m": _r(
            arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, plan.params.stem_allowance_m)[1]
        ),
        "shoulder_radius_m": _r(robot.shoulder_radius_m),
        "clearance_m": _r(robot.clearance_m),
        "lift_min_m": _r(robot.lift_min_m),
        "lift_max_m": _r(robot.lift_max_m),
        "base_length_m": _r(robot.base_length_m),
        "shoulder_speed_m_s": robot.shoulder_speed_m_s,
        "drive_speed_m_s": robot.drive_speed_m_s,
        "arm_speed_m_s": robot.arm_speed_m_s,
        "pick_s": robot.pick_s,
        "safety_distance_m": robot.safety_distance_m,
        "setup_s": robot.zone_setup_s,
        "route": _Lazy(lambda: _steps(route)) if lazy else list(_steps(route)),
        "finish_s": _r(route.finish_s),
    }


def _apples(plan: Plan) -> Iterator[dict[str, Any]]:
    for tree in plan.world.trees:
        xyz = np.asarray(tree.apple_xyz, dtype=np.float64).tolist()  # plain floats, at once
        radius = np.asarray(tree.apple_radius_m, dtype=np.float64).tolist()
        for i, (p, r) in enumerate(zip(xyz, radius, strict=True)):
            yield {
                "id": f"{tree.id}-a{i}",
                "tree": tree.id,
                "xyz": _rounded(p),
                "radius_m": _r(r),
            }


def _zones(plan: Plan) -> Iterator[dict[str, Any]]:
    for tp in plan.trees:
        for z in tp.zones:
            yield {
                "id": z.id,
                "tree": tp.tree,
                "side": z.side,
                "center": _xyz(z.center),
                "apples": [f"{tp.tree}-a{a}" for a in sorted(z.picks)],
            }


def _unreachable(plan: Plan) -> Iterator[dict[str, Any]]:
    for tp in plan.trees:
        for a, reason in tp.unreachable:
            yield {"apple": f"{tp.tree}-a{a}", "tree": tp.tree, "reason": reason}


def _row(row: Row, world: World) -> dict[str, Any]:
    """A row: its line ``y_m`` from ``x_start_m`` to ``x_end_m`` in the row frame (the
    world's own axes when it has none), and its ends in the world's x, y."""
    ends = np.array([[row.x_start_m, row.y_m], [row.x_end_m, row.y_m]])
    if world.frame is not None:
        ends = world.frame.to_world(ends)
    return {
        "index": row.index,
        "y_m": _r(row.y_m),
        "x_start_m": _r(row.x_start_m),
        "x_end_m": _r(row.x_end_m),
        "start_xy": _xyz(ends[0]),
        "end_xy": _xyz(ends[1]),
    }


def _frame(world: World) -> dict[str, Any]:
    """``row_frame`` for a world whose rows do not run along x (none otherwise)."""
    if world.frame is None:
        return {}
    return {
        "row_frame": {
            "heading_deg": _r(world.frame.heading_deg),
            "origin_xy": _xyz(world.frame.origin_xy),
        }
    }


def _ground(world: World) -> dict[str, Any]:
    """``ground`` for a world whose ground is not flat at z = 0 (none otherwise)."""
    if world.ground.is_flat:
        return {}
    return {
        "ground": {
            "source": world.ground.source,
            "points_xyz": [_xyz(p) for p in world.ground.points_xyz],
        }
    }


def _plan_data(plan: Plan, lazy: bool, obstacles_sha256: Digest | None = None) -> dict[str, Any]:
    """The plan's fields; with ``lazy`` its long lists are :class:`_Lazy` generators.
    ``obstacles_sha256``: the digest of the obstacle file written beside the plan, or a
    function giving it (called when the field is written, last; the field is left out
    without one)."""

    def listed(make: Callable[[], Iterable[Any]]) -> Any:
        return _Lazy(make) if lazy else list(make())

    def digest(value: str | Callable[[], str]) -> Any:
        if isinstance(value, str):
            return value
        return _Deferred(value) if lazy else value()

    world = plan.world
    metrics = {k: (_r(v) if isinstance(v, float) else v) for k, v in asdict(plan.metrics).items()}
    return {
        "format": FORMAT,
        "world": {
            "name": world.name,
            "trees": len(world.trees),
            "apples": world.n_apples,
            "rows": [_row(r, world) for r in world.rows],
            "row_spacing_m": _r(world.row_spacing_m),
            "tree_spacing_m": _r(world.tree_spacing_m),
            "headland_m": _r(world.headland_m),
            **_frame(world),
            **_ground(world),
            "tree_list": [
                {"id": t.id, "base": _xyz(t.base_xyz), "wood_faces": wood_counts(t)[1]}
                for t in world.trees
            ],
        },
        "beta_m": _r(plan.beta_m),
        "zoning": plan.params.zoning,
        "seed": plan.params.seed,
        "obstacles": OBSTACLES_FILE,
        "apples": listed(lambda: _apples(plan)),
        "zones": listed(lambda: _zones(plan)),
        "robots": listed(lambda: (_route(r, plan, lazy) for r in plan.routes)),
        "unreachable": listed(lambda: _unreachable(plan)),
        "metrics": metrics,
        # last: a digest still being computed is asked for only once the rest is written
        **({} if obstacles_sha256 is None else {"obstacles_sha256": digest(obstacles_sha256)}),
    }


def plan_to_dict(plan: Plan, obstacles_sha256: str | None = None) -> dict[str, Any]:
    """The plan as JSON-ready data (the contract's fields and ours)."""
    return _plan_data(plan, lazy=False, obstacles_sha256=obstacles_sha256)


def _holds_lazy(value: Any) -> bool:
    return isinstance(value, dict) and any(
        isinstance(v, (_Lazy, _Deferred)) for v in value.values()
    )


_INF = float("inf")


def _items(values: list[Any], level: int) -> list[str]:
    """:func:`_text` of each of ``values`` at ``level``, finite floats and strings written
    in place (most of a plan's values: a call for each was most of the writing time)."""
    return [
        float.__repr__(v)
        if type(v) is float and v - v == 0.0
        else _string(v)
        if type(v) is str
        else _text(v, level)
        for v in values
    ]


def _text(value: Any, level: int) -> str:
    """``json.dumps(value, indent=1)`` written ``level`` deep, for the plan's kinds of data
    (str keys; str, float, int, bool, None, lists and dicts), without the encoder's
    generators: about 1.5x faster. Anything else goes through ``json.dumps`` itself."""
    kind = type(value)
    if kind is str:
        return _string(value)
    if kind is float:
        if value != value:
            return "NaN"
        if value in (_INF, -_INF):
            return "Infinity" if value > 0 else "-Infinity"
        return float.__repr__(value)
    if kind is int:
        return int.__repr__(value)
    if kind is list:
        if not value:
            return "[]"
        pad = "\n" + " " * (level + 1)
        return "[" + pad + ("," + pad).join(_items(value, level + 1)) + "\n" + " " * level + "]"
    if kind is dict and all(type(k) is str for k in value):
        if not value:
            return "{}"
        pad = "\n" + " " * (level + 1)
        keys = [_string(k) + ": " for k in value]
        parts = [k + v for k, v in zip(keys, _items(list(value.values()), level + 1), strict=True)]
        return "{" + pad + ("," + pad).join(parts) + "\n" + " " * level + "}"
    if value is True:
        return "true"
    if value is False:
        return "false"
    if value is None:
        return "null"
    return json.dumps(value, indent=1).replace("\n", "\n" + " " * level)


def _items_text(items: list[Any], level: int) -> str:
    """The items of a list ``level`` deep, each on its own lines, without the brackets
    (each item is preceded by its line break and indent)."""
    pad = "\n" + " " * (level + 1)
    return pad + ("," + pad).join([_text(item, level + 1) for item in items])


def _chunks(value: Any, level: int) -> Iterator[str]:
    """The text of ``value`` as ``json.dumps(..., indent=1)`` writes it ``level`` deep.

    Only dicts holding a :class:`_Lazy` list are taken apart; a lazy list's plain items
    are encoded up to ``BATCH_ITEMS`` at a time (one ``json.dumps`` of the batch, its
    brackets cut off).
    """
    pad = "\n" + " " * (level + 1)
    if _holds_lazy(value):
        sep = "{"
        for key, item in value.items():
            yield f"{sep}{pad}{json.dumps(key)}: "
            yield from _chunks(item, level + 1)
            sep = ","
        yield "\n" + " " * level + "}"
    elif isinstance(value, _Lazy):
        sep = "["
        batch: list[Any] = []
        for item in value.make():
            lazy = _holds_lazy(item)
            if batch and (lazy or len(batch) >= BATCH_ITEMS):
                yield sep + _items_text(batch, level)
                sep, batch = ",", []
            if lazy:
                yield sep + pad
                yield from _chunks(item, level + 1)
                sep = ","
            else:
                batch.append(item)
        if batch:
            yield sep + _items_text(batch, level)
            sep = ","
        yield "[]" if sep == "[" else "\n" + " " * level + "]"
    elif isinstance(value, _Deferred):
        yield _text(value.make(), level)
    else:  # a small value: the encoder's text, indented to this depth
        yield _text(value, level)


def plan_chunks(plan: Plan, obstacles_sha256: Digest | None = None) -> Iterator[str]:
    """The text of ``plan.json`` in pieces, generated as they are asked for."""
    yield from _chunks(_plan_data(plan, lazy=True, obstacles_sha256=obstacles_sha256), 0)
    yield "\n"


def write_plan_text(plan: Plan, out: IO[str], obstacles_sha256: Digest | None = None) -> None:
    """Write :func:`plan_chunks` to the text stream ``out``, about a megabyte at a time."""
    batch: list[str] = []
    size = 0
    for chunk in plan_chunks(plan, obstacles_sha256):
        batch.append(chunk)
        size += len(chunk)
        if size >= WRITE_CHUNK_CHARS:
            out.write("".join(batch))
            batch, size = [], 0
    out.write("".join(batch))


def write_plan_json(plan: Plan, path: str | Path, obstacles_sha256: Digest | None = None) -> Path:
    """Write ``plan.json`` for ``plan`` to ``path`` in one pass (see the module docstring);
    ``obstacles_sha256``: the digest of the obstacle file beside it, recorded in the plan."""
    path = Path(path)
    with path.open("w", encoding="utf-8") as out:
        write_plan_text(plan, out, obstacles_sha256)
    return path


def dumps_plan(data: dict[str, Any]) -> str:
    """The text of ``plan.json`` for :func:`plan_to_dict` data."""
    return json.dumps(data, indent=1, sort_keys=False) + "\n"


def plan_json(plan: Plan, obstacles_sha256: str | None = None) -> str:
    """The text of ``plan.json`` (the same bytes :func:`write_plan_json` writes)."""
    return "".join(plan_chunks(plan, obstacles_sha256))
