"""Field events: what the robots report while they harvest, one JSON object per line.

Times are seconds since the plan's start (``t_s``), the file sorted by time::

    {"t_s": 812.0, "robot": "r0", "event": "picked", "apple": "t3-a17"}
    {"t_s": 815.5, "robot": "r0", "event": "failed", "apple": "t3-a18"}
    {"t_s": 900.0, "robot": "r1", "event": "down"}
    {"t_s": 2700.0, "robot": "r1", "event": "up"}
    {"t_s": 950.0, "robot": "r0", "event": "found", "apple": "t3-n1", "tree": "t3",
     "xyz": [x, y, z]}
    {"t_s": 960.0, "robot": "r0", "event": "missing", "apple": "t3-a40"}

``failed``: the pick was tried and the apple is still on the tree; ``down``: the
robot stops where it is, until its ``up`` (none: gone for the day); ``found``: an
apple no plan knew (a new id); ``missing``: the apple is not there any more.

:func:`read_events` checks every line against the plan it belongs to and raises
one-line :class:`~orchard.errors.InputError` naming the file and the line number;
:func:`events_text` writes the same format back (stable bytes).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from orchard.errors import InputError

KINDS = ("picked", "failed", "down", "up", "found", "missing")
APPLE_KINDS = ("picked", "failed", "found", "missing")
DONE_KINDS = ("picked", "missing")
MAX_TIME_S = 1e9  # no harvest lasts 31 years
FOUND_RADIUS_M = 10.0  # a found apple lies within this distance of its tree (base, apples)
MAX_LINE_CHARS = 10_000


@dataclass(frozen=True)
class Event:
    """One field event (``line``: its line number in the file, 0 when made in memory)."""

    t_s: float
    robot: str
    event: str
    apple: str | None = None
    tree: str | None = None
    xyz: tuple[float, float, float] | None = None
    line: int = 0

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"t_s": _r(self.t_s), "robot": self.robot, "event": self.event}
        if self.apple is not None:
            out["apple"] = self.apple
        if self.tree is not None:
            out["tree"] = self.tree
        if self.xyz is not None:
            out["xyz"] = [_r(v) for v in self.xyz]
        return out


@dataclass(frozen=True)
class PlanIds:
    """What events are checked against: the plan's robots, apples and trees."""

    robots: frozenset[str]
    apples: frozenset[str]
    # tree id -> the box (lo xyz, hi xyz) of its base and its apples in the plan
    trees: Mapping[str, tuple[tuple[float, ...], tuple[float, ...]]]
    done: frozenset[str] = frozenset()  # a continuation's apples already off the tree
    # a continuation's robots down at its start: robot -> (down since, up or None)
    down: Mapping[str, tuple[float, float | None]] = field(default_factory=dict)

    @classmethod
    def of(cls, plan: Mapping[str, Any]) -> PlanIds:
        points: dict[str, list[Any]] = {}
        for t in plan.get("world", {}).get("tree_list", []):
            points.setdefault(str(t["id"]), []).append(t["base"])
        for a in plan["apples"]:
            points.setdefault(str(a["tree"]), []).append(a["xyz"])
        trees = {}
        for tree, pts in points.items():
            xyz = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
            trees[tree] = (tuple(xyz.min(axis=0).tolist()), tuple(xyz.max(axis=0).tolist()))
        return cls(
            robots=frozenset(str(r["id"]) for r in plan["robots"]),
            apples=frozenset(str(a["id"]) for a in plan["apples"]),
            trees=trees,
            done=frozenset(str(d["apple"]) for d in plan.get("done", [])),
            down={
                str(r["id"]): plan_down(r)  # type: ignore[misc]
                for r in plan["robots"]
                if plan_down(r) is not None
            },
        )


def plan_down(robot: Mapping[str, Any]) -> tuple[float, float | None] | None:
    """A continuation robot's ``down`` entry ``[since_s, up_s or null]``, if it has one."""
    d = robot.get("down")
    if not isinstance(d, list) or len(d) != 2:
        return None
    return float(d[0]), (None if d[1] is None else float(d[1]))


def _r(x: float) -> float:
    value = round(float(x), 9)
    return 0.0 if value == 0 else value


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _field(obj: dict[str, Any], key: str, where: str) -> Any:
    if key not in obj:
        raise InputError(f"{where}: has no {key!r}")
    return obj[key]


def _parse(text: str, where: str, number: int) -> Event:
    try:
        obj = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise InputError(f"{where}: not JSON: {exc.msg if hasattr(exc, 'msg') else exc}") from None
    if not isinstance(obj, dict):
        raise InputError(f"{where}: an event must be a JSON object, got {type(obj).__name__}")
    t = _field(obj, "t_s", where)
    if not _is_num(t) or not math.isfinite(t) or not 0 <= t <= MAX_TIME_S:
        raise InputError(
            f"{where}: t_s must be a number of seconds in 0..{MAX_TIME_S:g}, got {t!r}"
        )
    robot = _field(obj, "robot", where)
    if not isinstance(robot, str) or not robot:
        raise InputError(f"{where}: robot must be a robot id, got {robot!r}")
    kind = _field(obj, "event", where)
    if kind not in KINDS:
        raise InputError(f"{where}: event must be one of {', '.join(KINDS)}, got {kind!r}")
    allowed = {"t_s", "robot", "event"}
    apple = tree = xyz = None
    if kind in APPLE_KINDS:
        allowed.add("apple")
        apple = _field(obj, "apple", where)
        if not isinstance(apple, str) or not apple:
            raise InputError(f"{where}: apple must be an apple id, got {apple!r}")
    if kind == "found":
        allowed |= {"tree", "xyz"}
        tree = _field(obj, "tree", where)
        if not isinstance(tree, str):
            raise InputError(f"{where}: tree must be a tree id, got {tree!r}")
        raw = _field(obj, "xyz", where)
        if (
            not isinstance(raw, list)
            or len(raw) != 3
            or not all(_is_num(v) and math.isfinite(v) for v in raw)
        ):
            raise InputError(f"{where}: xyz must be three finite numbers, got {raw!r}")
        xyz = (float(raw[0]), float(raw[1]), float(raw[2]))
    extra = sorted(set(obj) - allowed)
    if extra:
        raise InputError(f"{where}: unknown field(s) for a {kind!r} event: {', '.join(extra)}")
    return Event(float(t), robot, kind, apple, tree, xyz, number)


class _Checker:
    """Replays events in order and refuses the impossible ones."""

    def __init__(self, ids: PlanIds) -> None:
        self.ids = ids
        self.apples = set(ids.apples)
        self.done: dict[str, int] = dict.fromkeys(ids.done, 0)  # apple -> line it went
        self.down: dict[str, int] = {}  # robot -> line it went down
        self.last_t = 0.0

    def check(self, e: Event, where: str) -> None:
        if e.t_s < self.last_t:
            raise InputError(f"{where}: time goes backwards ({e.t_s:g} s after {self.last_t:g} s)")
        self.last_t = e.t_s
        if e.robot not in self.ids.robots:
            known = ", ".join(sorted(self.ids.robots))
            raise InputError(f"{where}: unknown robot {e.robot!r} (the plan has {known})")
        held = self.ids.down.get(e.robot)
        if held is not None and held[0] <= e.t_s and (held[1] is None or e.t_s < held[1]):
            until = "for good" if held[1] is None else f"until {held[1]:g} s"
            raise InputError(
                f"{where}: robot {e.robot!r} reports {e.event!r} but is down in the plan "
                f"(since {held[0]:g} s, {until})"
            )
        if e.event == "up":
            if e.robot not in self.down:
                raise InputError(f"{where}: robot {e.robot!r} comes up but is not down")
            del self.down[e.robot]
            return
        if e.robot in self.down:
            raise InputError(
                f"{where}: robot {e.robot!r} reports {e.event!r} while down "
                f"(since line {self.down[e.robot]})"
            )
        if e.event == "down":
            self.down[e.robot] = e.line
            return
        assert e.apple is not None
        if e.event == "found":
            if e.apple in self.apples:
                raise InputError(f"{where}: found apple {e.apple!r} is not new (the id is taken)")
            box = self.ids.trees.get(str(e.tree))
            if box is None:
                raise InputError(f"{where}: unknown tree {e.tree!r}")
            assert e.xyz is not None
            lo, hi = box
            nearest = [min(max(v, a), b) for v, a, b in zip(e.xyz, lo, hi, strict=True)]
            gap = math.dist(e.xyz, nearest)
            if gap > FOUND_RADIUS_M:
                raise InputError(
                    f"{where}: found apple {e.apple!r} lies {gap:.1f} m from tree {e.tree!r} "
                    f"(its base and apples; more than {FOUND_RADIUS_M:g} m)"
                )
            self.apples.add(e.apple)
            return
        if e.apple not in self.apples:
            raise InputError(f"{where}: unknown apple {e.apple!r}")
        if e.apple in self.done:
            raise InputError(
                f"{where}: apple {e.apple!r} is already off the tree "
                + (f"(line {self.done[e.apple]})" if self.done[e.apple] else "(done in the plan)")
            )
        if e.event in DONE_KINDS:
            self.done[e.apple] = e.line


def parse_events(lines: Iterable[str], ids: PlanIds, source: str | Path | None) -> list[Event]:
    """Events of ``lines`` (blank lines skipped), checked against the plan's ``ids``."""
    checker = _Checker(ids)
    events = []
    for number, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        where = f"line {number}"
        try:
            if len(text) > MAX_LINE_CHARS:
                raise InputError(f"{where}: longer than {MAX_LINE_CHARS} characters")
            event = _parse(text, where, number)
            checker.check(event, where)
        except InputError as exc:
            raise InputError(exc.problem, source) from None
        events.append(event)
    return events


def read_events(path: str | Path, plan: Mapping[str, Any]) -> list[Event]:
    """The events of the JSON Lines file ``path``, checked against ``plan`` (a plan dict)."""
    return parse_events(events_lines(path), PlanIds.of(plan), path)


def events_lines(path: str | Path) -> list[str]:
    p = Path(path)
    if not p.is_file():
        raise InputError("events file not found", p)
    try:
        return p.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read events: {exc}", p) from None


def events_text(events: Sequence[Event]) -> str:
    """The JSON Lines text of ``events`` (one compact object a line)."""
    return "".join(json.dumps(e.as_json(), separators=(", ", ": ")) + "\n" for e in events)
