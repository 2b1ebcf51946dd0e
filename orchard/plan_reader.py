"""The one reader of ``plan.json``, for the validator and the pictures.

:func:`read_plan` loads a plan folder's ``plan.json`` (one-line
:class:`~orchard.errors.InputError` when it is missing, not JSON or not an
object), :func:`read_plan_obstacles` the obstacle mesh the plan names and
:func:`plan_obstacles_file` where it is (to read it piece by piece).
:func:`structure_problems` checks the plan's *shape*: every key that is needed
is there, lists are lists, ids are strings, numbers are numbers (not bools) and
points are ``[x, y, z]``, numbers of known fields are within ``MAX_MAGNITUDE``;
and every number anywhere in the plan, known field or not, is finite (JSON
readers accept ``NaN`` and ``Infinity``). It checks no
rule of the plan (coverage, reach, times...); those are the validator's.

Two levels: ``full=True`` (the validator) needs every field of the plan
contract (``docs/plan-format.md``) plus the robot figures the checks
use; ``full=False`` (the pictures) needs only what is drawn. Fields that are
present are always checked, whatever the level.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from orchard.errors import InputError
from orchard.world.ground import FLAT, SOURCES, Ground

PLAN_FILE = "plan.json"
DEFAULT_OBSTACLES = "obstacles.ply"
MAX_PROBLEMS = 50  # more are summed up in one last problem
# No length or time of a plan comes near this (1e9 m, 1e9 s = 31 years); beyond it the
# geometry overflows (squared lengths) and FCL's solvers misbehave.
MAX_MAGNITUDE = 1e9


@dataclass(frozen=True)
class Problem:
    """One structural problem: ``kind`` is ``format`` (a missing key, a wrong type) or
    ``number`` (NaN, infinite, negative where it may not be); ``where`` is the JSON path."""

    kind: str
    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


def read_plan(plan_dir: str | Path) -> dict[str, Any]:
    """``plan_dir/plan.json`` as a dict; :class:`InputError` naming the file otherwise."""
    path = Path(plan_dir) / PLAN_FILE
    if not path.is_file():
        raise InputError(f"no plan here ({PLAN_FILE} is missing)", path)
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise InputError(f"cannot read plan: {exc}", path) from None
    except ValueError:  # what json leaves to int(): a number of thousands of digits
        raise InputError("cannot read plan: it holds a number too long to read", path) from None
    if not isinstance(plan, dict):
        raise InputError(f"plan must be a JSON object, got {type(plan).__name__}", path)
    return plan


def plan_ground(plan: Mapping[str, Any]) -> Ground:
    """The ground a plan gives in ``world.ground`` (flat at z = 0 when it gives none)."""
    given = plan.get("world", {}).get("ground")
    if not given:
        return FLAT
    source = given.get("source", "file")
    return Ground(
        np.asarray(given["points_xyz"], dtype=np.float64),
        source if source in SOURCES else "file",
    )


def obstacles_path(plan_dir: str | Path, plan: Mapping[str, Any]) -> Path:
    """Where the obstacle mesh the plan names lies (``"obstacles"``, default obstacles.ply)."""
    name = plan.get("obstacles", DEFAULT_OBSTACLES)
    if not isinstance(name, str) or not name:
        raise InputError(f"the plan's 'obstacles' must be a file name, got {name!r}")
    return Path(plan_dir) / name


def plan_obstacles_file(plan_dir: str | Path, plan: Mapping[str, Any]) -> Path:
    """The obstacle file the plan names, which must exist; :class:`InputError` otherwise.
    Read it whole with :func:`read_plan_obstacles` or piece by piece
    (:func:`orchard.obstacle_file.read_layout`)."""
    path = obstacles_path(plan_dir, plan)
    if not path.is_file():
        raise InputError("obstacle mesh named by the plan is missing", path)
    return path


def read_plan_obstacles(plan_dir: str | Path, plan: Mapping[str, Any]) -> trimesh.Trimesh:
    """The obstacle mesh the plan names; :class:`InputError` naming the file otherwise."""
    from orchard.world.export import read_obstacles

    return read_obstacles(plan_obstacles_file(plan_dir, plan))


# --- the schema --------------------------------------------------------------------------
# A field spec is (key, kind, required_level) with kind one of the checkers below or a
# nested object / list spec. Level "core": needed by every reader; "full": by the validator.

_NUM = "num"  # finite number
_POS = "pos"  # finite, > 0
_NONNEG = "nonneg"  # finite, >= 0
_INT = "int"
_STR = "str"
_POINT = "point"  # [x, y, z] finite
_XY = "xy"  # [x, y] or [x, y, z] finite
_IDS = "ids"  # list of strings

Spec = tuple[str, Any, str]

_ROW: list[Spec] = [
    ("index", _INT, "core"),
    ("y_m", _NUM, "core"),
    ("x_start_m", _NUM, "core"),
    ("x_end_m", _NUM, "core"),
    ("start_xy", _XY, "opt"),
    ("end_xy", _XY, "opt"),
]
_FRAME: list[Spec] = [("heading_deg", _NUM, "core"), ("origin_xy", _XY, "core")]
_TREE: list[Spec] = [("id", _STR, "core"), ("base", _POINT, "core"), ("wood_faces", _INT, "opt")]
_GROUND: list[Spec] = [("source", _STR, "opt"), ("points_xyz", ("points",), "core")]
_WORLD: list[Spec] = [
    ("name", _STR, "full"),
    ("trees", _INT, "full"),
    ("apples", _INT, "full"),
    ("rows", ("list", _ROW), "opt"),
    ("row_spacing_m", _NONNEG, "opt"),
    ("tree_spacing_m", _NONNEG, "opt"),
    ("headland_m", _NONNEG, "opt"),
    ("row_frame", ("obj", _FRAME), "opt"),  # rows not along x: the frame they are in
    ("ground", ("obj", _GROUND), "opt"),  # ground not flat at z = 0: points it runs through
    ("tree_list", ("list", _TREE), "opt"),
]
_APPLE: list[Spec] = [
    ("id", _STR, "core"),
    ("tree", _STR, "core"),
    ("xyz", _POINT, "core"),
    ("radius_m", _NONNEG, "opt"),
]
_ZONE: list[Spec] = [
    ("id", _STR, "core"),
    ("tree", _STR, "core"),
    ("center", _POINT, "core"),
    ("apples", _IDS, "core"),
]
_MOVE: list[Spec] = [
    ("path", ("points",), "core"),
    ("length_m", _NONNEG, "full"),
    ("time_s", _NONNEG, "full"),
    ("shoulder_m", _NONNEG, "opt"),
    ("drive_m", _NONNEG, "opt"),
    ("status", _STR, "opt"),
]
_STEP: list[Spec] = [
    ("zone", _STR, "core"),
    ("unit", _STR, "opt"),
    ("base", _XY, "opt"),
    ("access", _XY, "opt"),  # the unit's access point, when the base follows the shoulder
    ("move", ("obj", _MOVE), "core"),
    ("picks", _IDS, "full"),
    ("arm_m", _NONNEG, "opt"),
    ("start_s", _NUM, "core"),
    ("end_s", _NUM, "core"),
]
ROBOT_FIGURES = (
    "reach_m",
    "arm_radius_m",
    "stem_allowance_m",
    "shoulder_radius_m",
    "shoulder_speed_m_s",
    "drive_speed_m_s",
    "arm_speed_m_s",
    "pick_s",
)
_ROBOT: list[Spec] = [
    ("id", _STR, "core"),
    ("model", _STR, "full"),
    ("depot", _POINT, "core"),
    ("reach_m", _POS, "full"),
    ("arm_radius_m", _NONNEG, "full"),
    ("stem_allowance_m", _NONNEG, "full"),
    ("shoulder_radius_m", _NONNEG, "full"),
    ("clearance_m", _NONNEG, "opt"),
    ("arm_clearance_m", _NONNEG, "opt"),
    ("lift_min_m", _NONNEG, "opt"),
    ("lift_max_m", _POS, "opt"),
    ("base_length_m", _POS, "opt"),
    ("shoulder_speed_m_s", _POS, "full"),
    ("drive_speed_m_s", _POS, "full"),
    ("arm_speed_m_s", _POS, "full"),
    ("pick_s", _NONNEG, "full"),
    ("safety_distance_m", _NONNEG, "opt"),
    ("setup_s", _NONNEG, "opt"),
    ("route", ("list", _STEP), "core"),
    ("finish_s", _NUM, "full"),
    ("lead_in", ("points",), "opt"),
]
_UNREACHABLE: list[Spec] = [("apple", _STR, "full"), ("reason", _STR, "full")]
METRICS = (
    "zones",
    "zones_lower_bound",
    "shoulder_moves",
    "shoulder_m",
    "arm_m",
    "makespan_s",
    "makespan_lower_bound_s",
)
_METRICS: list[Spec] = [(k, _NONNEG, "full") for k in METRICS]
_PARENT: list[Spec] = [
    ("plan_sha256", _STR, "core"),
    ("at_s", _NONNEG, "core"),
    ("events_sha256", _STR, "core"),
    ("folder", _STR, "opt"),
    ("inherited_done", _INT, "opt"),
]
_DONE: list[Spec] = [
    ("apple", _STR, "core"),
    ("robot", _STR, "core"),
    ("t_s", _NONNEG, "core"),
    ("event", _STR, "core"),
]
_PLAN: list[Spec] = [
    ("format", _STR, "full"),
    ("world", ("obj", _WORLD), "core"),
    ("beta_m", _POS, "full"),
    ("obstacles", _STR, "full"),
    ("obstacles_sha256", _STR, "opt"),  # the obstacle file's digest (orchard's plans)
    ("apples", ("list", _APPLE), "core"),
    ("zones", ("list", _ZONE), "core"),
    ("robots", ("list", _ROBOT), "core"),
    ("unreachable", ("list", _UNREACHABLE), "full"),
    ("metrics", ("obj", _METRICS), "full"),
    ("parent", ("obj", _PARENT), "opt"),  # a continuation plan (orchard replan)
    ("done", ("list", _DONE), "opt"),
]


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


class _Walk:
    def __init__(self, full: bool) -> None:
        self.full = full
        self.found: list[Problem] = []

    def add(self, kind: str, where: str, message: str) -> None:
        self.found.append(Problem(kind, where, message))

    def number(self, v: Any, where: str, kind: str) -> None:
        if not _is_num(v):
            self.add("format", where, f"must be a number, got {_short(v)}")
        elif not math.isfinite(v):
            pass  # reported by _non_finite, which looks at every number of the plan
        elif abs(v) > MAX_MAGNITUDE:
            self.add("number", where, f"must be within +-{MAX_MAGNITUDE:g}, got {v!r}")
        elif kind == _POS and v <= 0:
            self.add("number", where, f"must be > 0, got {v!r}")
        elif kind == _NONNEG and v < 0:
            self.add("number", where, f"must be >= 0, got {v!r}")

    def point(self, v: Any, where: str, sizes: tuple[int, ...] = (3,)) -> None:
        if type(v) is list and len(v) in sizes and all(_plain_in_range(x) for x in v):
            return  # the common case, settled without building a path per coordinate
        if not isinstance(v, list) or len(v) not in sizes:
            want = " or ".join(f"{n} numbers" for n in sizes)
            self.add("format", where, f"must be a list of {want}, got {_short(v)}")
            return
        for i, x in enumerate(v):
            self.number(x, f"{where}[{i}]", _NUM)

    def value(self, v: Any, kind: Any, where: str) -> None:
        if kind in (_NUM, _POS, _NONNEG):
            self.number(v, where, kind)
        elif kind == _INT:
            if not isinstance(v, int) or isinstance(v, bool):
                self.add("format", where, f"must be an integer, got {_short(v)}")
        elif kind == _STR:
            if not isinstance(v, str):
                self.add("format", where, f"must be a string, got {_short(v)}")
        elif kind == _POINT:
            self.point(v, where)
        elif kind == _XY:
            self.point(v, where, (2, 3))
        elif kind == _IDS:
            if not isinstance(v, list):
                self.add("format", where, f"must be a list of ids, got {_short(v)}")
                return
            for i, x in enumerate(v):
                if not isinstance(x, str):
                    self.add("format", f"{where}[{i}]", f"must be a string id, got {_short(x)}")
        elif kind[0] == "points":
            if not isinstance(v, list) or not v:
                self.add("format", where, f"must be a non-empty list of points, got {_short(v)}")
                return
            for i, p in enumerate(v):
                self.point(p, f"{where}[{i}]")
        elif kind[0] == "obj":
            self.obj(v, kind[1], where)
        elif kind[0] == "list":
            if not isinstance(v, list):
                self.add("format", where, f"must be a list, got {_short(v)}")
                return
            for i, item in enumerate(v):
                self.obj(item, kind[1], f"{where}[{i}]")

    def obj(self, v: Any, spec: list[Spec], where: str) -> None:
        if not isinstance(v, dict):
            self.add("format", where or "plan", f"must be an object, got {_short(v)}")
            return
        for key, kind, level in spec:
            path = f"{where}.{key}" if where else key
            if key not in v:
                if level == "core" or (level == "full" and self.full):
                    self.add("format", where or "plan", f"has no {key!r}")
                continue
            self.value(v[key], kind, path)


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _plain_in_range(x: Any) -> bool:
    """``x`` is an int or float (not a bool) within +-MAX_MAGNITUDE (so finite)."""
    return (type(x) is float or type(x) is int) and -MAX_MAGNITUDE <= x <= MAX_MAGNITUDE


def _all_finite(v: Any) -> bool:
    """No NaN or infinite float anywhere in ``v`` (the fast test; no paths built)."""
    stack = [v]
    while stack:
        item = stack.pop()
        if isinstance(item, float):
            if not math.isfinite(item):
                return False
        elif isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return True


def _non_finite(v: Any, where: str, out: list[Problem]) -> None:
    """Every NaN or infinite number anywhere in the plan, known field or not."""
    if isinstance(v, float):
        if not math.isfinite(v):
            out.append(Problem("number", where or "plan", f"must be a finite number, got {v!r}"))
    elif isinstance(v, dict):
        for key, item in v.items():
            _non_finite(item, f"{where}.{key}" if where else str(key), out)
    elif isinstance(v, list):
        for i, item in enumerate(v):
            _non_finite(item, f"{where}[{i}]", out)


def structure_problems(plan: Any, *, full: bool = True) -> list[Problem]:
    """Every structural problem of a plan dict (see the module docstring), at most
    :data:`MAX_PROBLEMS` of them plus one line counting the rest."""
    walk = _Walk(full)
    walk.obj(plan, _PLAN, "")
    found: list[Problem] = []
    if not _all_finite(plan):
        _non_finite(plan, "", found)
    found += walk.found
    if full and not found and plan["format"] != "orchard-plan/1":
        found.append(Problem("format", "format", f"unknown format {plan['format']!r}"))
    if len(found) > MAX_PROBLEMS:
        rest = len(found) - MAX_PROBLEMS
        found = [*found[:MAX_PROBLEMS], Problem("format", "plan", f"and {rest} more problems")]
    return found


def require_structure(plan: Any, *, full: bool = False) -> None:
    """Raise one-line :class:`InputError` naming the first structural problem, if any."""
    found = structure_problems(plan, full=full)
    if found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise InputError(f"plan field {found[0]}{more}")
