"""Seeded stochastic execution of a written plan: the events a harvest along it might report.

Each robot follows its route from the plan folder (read through
:mod:`orchard.plan_reader`): a step starts when the robot is free, but never
before the plan says (the plan's safety waits are kept); its move, then for each
apple in pick order the arm's share of the zone's arm path and a pick. Every
duration is scaled by ``max(0.1, 1 + time_noise * N(0, 1))``. An apple is
``missing`` with probability ``missing`` (the arm goes there, nothing to pick);
else each try fails with probability ``pick_failure``, up to ``1 + retries``
tries, each reported (``failed`` or ``picked``). After a zone, each of its apples
brings a ``found`` apple with probability ``found`` (a new apple 5-15 cm from it).
A robot goes ``down`` at its stated time, aborting what it was doing, and comes
``up`` after the stated duration (none: gone for the day) to redo it.

Robot ``r`` draws from ``SeedSequence([seed, r])``: the same plan and options give
the same events, byte for byte.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from orchard.durations import parse_duration_s as parse_any_duration_s
from orchard.errors import InputError
from orchard.field.events import MAX_TIME_S, Event, _r

FOUND_OFFSET_M = (0.05, 0.15)


def parse_duration_s(text: str, what: str) -> float:
    """``"2h"``, ``"30min"``, ``"90s"``, ``"1h30min"``, ``"1.5h"`` or plain seconds, as seconds
    (:func:`orchard.durations.parse_duration_s`, up to the events' largest time)."""
    return parse_any_duration_s(text, what, max_s=MAX_TIME_S)


@dataclass(frozen=True)
class Breakdown:
    """Robot ``robot`` goes down at ``at_s`` for ``for_s`` seconds (None: for good)."""

    robot: str
    at_s: float
    for_s: float | None = None

    @classmethod
    def parse(cls, text: str) -> Breakdown:
        """``r2@2h`` (for good) or ``r2@2h+30min``."""
        robot, at, rest = text.partition("@")
        if not at or not robot.strip():
            raise InputError(f"--down {text!r}: give ROBOT@TIME[+DURATION], e.g. r2@2h+30min")
        when, plus, length = rest.partition("+")
        return cls(
            robot.strip(),
            parse_duration_s(when, f"--down {text!r}"),
            parse_duration_s(length, f"--down {text!r}") if plus else None,
        )


@dataclass(frozen=True)
class FieldModel:
    """How the field departs from the plan."""

    pick_failure: float = 0.0
    retries: int = 0
    found: float = 0.0
    missing: float = 0.0
    time_noise: float = 0.0
    down: tuple[Breakdown, ...] = field(default_factory=tuple)
    until_s: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("pick_failure", "found", "missing"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
                raise InputError(
                    f"--{name.replace('_', '-')} must be a probability in 0..1, got {value!r}"
                )
        if not (isinstance(self.time_noise, int | float) and 0.0 <= self.time_noise <= 1.0):
            raise InputError(f"--time-noise must be in 0..1, got {self.time_noise!r}")
        if (
            isinstance(self.retries, bool)
            or not isinstance(self.retries, int)
            or not 0 <= self.retries <= 100
        ):
            raise InputError(f"--retries must be an integer in 0..100, got {self.retries!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"--seed must be a non-negative integer, got {self.seed!r}")
        if self.until_s is not None and not (
            math.isfinite(self.until_s) and 0 <= self.until_s <= MAX_TIME_S
        ):
            raise InputError(f"--until must be a time in 0..{MAX_TIME_S:g} s, got {self.until_s!r}")


class _Robot:
    """One robot's clock, its breakdowns and the events it reports."""

    def __init__(self, rid: str, model: FieldModel, rng: np.random.Generator) -> None:
        self.rid, self.model, self.rng = rid, model, rng
        self.clock = 0.0
        self.gone = False
        self.pending = sorted(
            ((b.at_s, b.for_s) for b in model.down if b.robot == rid), key=lambda b: b[0]
        )
        self.events: list[Event] = []

    def scaled(self, seconds: float) -> float:
        if self.model.time_noise <= 0:
            return seconds
        return seconds * max(0.1, 1.0 + self.model.time_noise * float(self.rng.standard_normal()))

    def do(self, seconds: float) -> bool:
        """Spend ``seconds`` of work; False when the robot went down for good first.
        A breakdown during the work aborts it; the work is done again after ``up``."""
        while True:
            if self.gone:
                return False
            if self.pending and self.pending[0][0] < self.clock + seconds:
                at, length = self.pending.pop(0)
                at = max(at, self.clock)
                self.emit(at, "down")
                if length is None:
                    self.gone = True
                    return False
                self.clock = at + length
                self.emit(self.clock, "up")
                continue
            self.clock += seconds
            return True

    def wait_until(self, t_s: float) -> None:
        """Stand until ``t_s`` (a planned wait); a breakdown meanwhile is reported at its time."""
        while not self.gone and self.pending and self.pending[0][0] < t_s:
            at, length = self.pending.pop(0)
            at = max(at, self.clock)
            self.emit(at, "down")
            if length is None:
                self.gone = True
                return
            self.clock = at + length
            self.emit(self.clock, "up")
        self.clock = max(self.clock, t_s)

    def emit(self, t: float, kind: str, **extra: Any) -> None:
        self.events.append(Event(_r(t), self.rid, kind, **extra))

    def finish(self) -> None:
        """Breakdowns after the route's end are reported too."""
        for at, length in self.pending:
            if self.gone:
                break
            at = max(at, self.clock)
            self.emit(at, "down")
            if length is None:
                self.gone = True
            else:
                self.clock = at + length
                self.emit(self.clock, "up")


def _found_id(tree: str, taken: set[str]) -> str:
    k = 0
    while f"{tree}-n{k}" in taken:
        k += 1
    taken.add(f"{tree}-n{k}")
    return f"{tree}-n{k}"


def _run_robot(
    entry: Mapping[str, Any],
    model: FieldModel,
    rng: np.random.Generator,
    apples: Mapping[str, Mapping[str, Any]],
    taken: set[str],
) -> list[Event]:
    bot = _Robot(str(entry["id"]), model, rng)
    arm_speed = float(entry["arm_speed_m_s"])
    pick_s = float(entry["pick_s"])
    setup_s = float(entry.get("setup_s", 0.0))  # per zone; older plans have none
    for step in entry["route"]:
        bot.wait_until(float(step["start_s"]))
        if not bot.do(bot.scaled(float(step["move"]["time_s"]) + setup_s)):
            break
        picks = list(step["picks"])
        reach_s = float(step.get("arm_m", 0.0)) / arm_speed / max(len(picks), 1)
        seen = []
        for apple in picks:
            if not bot.do(bot.scaled(reach_s)):
                break
            if rng.random() < model.missing:
                bot.emit(bot.clock, "missing", apple=apple)
                continue
            seen.append(apple)
            for _ in range(model.retries + 1):
                if not bot.do(bot.scaled(pick_s)):
                    break
                if rng.random() >= model.pick_failure:
                    bot.emit(bot.clock, "picked", apple=apple)
                    break
                bot.emit(bot.clock, "failed", apple=apple)
            if bot.gone:
                break
        if bot.gone:
            break
        for apple in seen:
            if rng.random() < model.found:
                a = apples[apple]
                direction = rng.standard_normal(3)
                direction /= max(float(np.linalg.norm(direction)), 1e-12)
                offset = direction * rng.uniform(*FOUND_OFFSET_M)
                xyz = tuple(_r(v) for v in np.asarray(a["xyz"], dtype=float) + offset)
                tree = str(a["tree"])
                bot.emit(bot.clock, "found", apple=_found_id(tree, taken), tree=tree, xyz=xyz)
    bot.finish()
    return bot.events


def simulate_plan(plan: Mapping[str, Any], model: FieldModel) -> list[Event]:
    """The events of executing ``plan`` (a plan dict) under ``model``, sorted by time."""
    robots = [str(r["id"]) for r in plan["robots"]]
    for b in model.down:
        if b.robot not in robots:
            raise InputError(f"--down {b.robot}: unknown robot (the plan has {', '.join(robots)})")
    apples = {str(a["id"]): a for a in plan["apples"]}
    taken = set(apples)
    streams: list[list[Event]] = []
    for r, entry in enumerate(plan["robots"]):
        rng = np.random.default_rng(np.random.SeedSequence([model.seed, r]))
        streams.append(_run_robot(entry, model, rng, apples, taken))
    merged = sorted(
        ((e.t_s, r, i, e) for r, stream in enumerate(streams) for i, e in enumerate(stream)),
        key=lambda item: item[:3],
    )
    out = [e for _, _, _, e in merged]
    if model.until_s is not None:
        out = [e for e in out if e.t_s <= model.until_s]
    return out


def parse_breakdowns(texts: Sequence[str]) -> tuple[Breakdown, ...]:
    return tuple(Breakdown.parse(t) for t in texts)
