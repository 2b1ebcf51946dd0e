"""A continuation plan's own rules: a plan with ``parent`` and ``done`` (``orchard replan``).

Read from the plan, the events file kept beside it (``events.jsonl``) and, when it
can be found, the parent plan folder (``--parent DIR``, or the folder named by
``parent.folder`` beside the continuation). Nothing of the planner is used: the
events are read here with a reader of their own.

- the events file is the one the plan was made from (``parent.events_sha256``);
- ``done`` holds the parent's ``done`` (its first ``parent.inherited_done`` entries:
  checked against the parent when its folder is there, otherwise no later than the
  first event), then exactly the ``picked`` and ``missing`` events up to ``at_s``;
- nothing done is picked again; no route step starts before ``at_s``;
- no robot works while down: no step overlaps a ``down`` .. ``up`` interval that
  began by ``at_s`` (no ``up``: the rest of the day; a ``down`` after ``at_s`` was
  not known when the plan was made);
- the parent's ``plan.json`` has the sha256 the plan records, and every apple of the
  parent is an apple of the continuation, at the same place.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

from orchard.digest import file_sha256
from orchard.plan_reader import structure_problems
from orchard.validate.findings import Finding

EVENTS_FILE = "events.jsonl"
TIME_TOL_S = 1e-6


def is_continuation(plan: dict[str, Any]) -> bool:
    return "parent" in plan or "done" in plan


def _events(path: Path) -> tuple[list[dict[str, Any]], list[Finding]]:
    out, bad = [], []
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        return [], [Finding("events", EVENTS_FILE, f"cannot read: {exc}")]
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            e = json.loads(line)
        except json.JSONDecodeError as exc:
            bad.append(Finding("events", f"{EVENTS_FILE} line {n}", f"not JSON: {exc.msg}"))
            continue
        t = e.get("t_s") if isinstance(e, dict) else None
        if not isinstance(t, int | float) or isinstance(t, bool) or not math.isfinite(t):
            bad.append(Finding("events", f"{EVENTS_FILE} line {n}", "no finite t_s"))
            continue
        out.append(e)
    return out, bad


def _key(d: dict[str, Any]) -> tuple[str, str, float, str]:
    return (
        str(d.get("apple")),
        str(d.get("robot")),
        round(float(d["t_s"]), 6),
        str(d.get("event")),
    )


def _check_done(
    plan: dict[str, Any], events: list[dict[str, Any]], parent: dict[str, Any] | None
) -> list[Finding]:
    """``done`` = the parent's ``done`` (its first ``parent.inherited_done`` entries) + the
    ``picked`` and ``missing`` events up to ``at_s``."""
    at = float(plan["parent"]["at_s"])
    n = plan["parent"].get("inherited_done", 0)
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= len(plan["done"]):
        return [Finding("format", "parent.inherited_done", f"must be 0..{len(plan['done'])}")]
    want = Counter(
        _key(e)
        for e in events
        if e.get("event") in ("picked", "missing") and float(e["t_s"]) <= at + TIME_TOL_S
    )
    have = Counter(_key(d) for d in plan["done"][n:])
    findings = []
    for k in sorted(want - have):
        findings.append(Finding("done", k[0], f"{k[3]} by {k[1]} at {k[2]} s is not in done"))
    for k in sorted(have - want):
        findings.append(Finding("done", k[0], f"{k[3]} at {k[2]} s matches no event up to at_s"))
    inherited = Counter(_key(d) for d in plan["done"][:n])
    if parent is not None:
        theirs = Counter(_key(d) for d in parent.get("done", []))
        for k in sorted(theirs - inherited):
            findings.append(Finding("done", k[0], "done in the parent plan but not here"))
        for k in sorted(inherited - theirs):
            findings.append(Finding("done", k[0], "not done in the parent plan"))
    else:
        first = min((float(e["t_s"]) for e in events), default=at)
        for k in sorted(inherited):
            if k[2] > first + TIME_TOL_S:
                findings.append(Finding("done", k[0], f"{k[3]} at {k[2]} s after the events began"))
    counts = Counter(str(d.get("apple")) for d in plan["done"])
    for apple, count in sorted(counts.items()):
        if count > 1:
            findings.append(Finding("done", apple, f"done {count} times"))
    return findings


def _time(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _check_routes(plan: dict[str, Any], events: list[dict[str, Any]]) -> list[Finding]:
    at = float(plan["parent"]["at_s"])
    done = {str(d.get("apple")) for d in plan["done"]}
    down: dict[str, list[list[float]]] = {}
    for e in events:
        robot = str(e.get("robot"))
        if e.get("event") == "down":
            down.setdefault(robot, []).append([float(e["t_s"]), math.inf])
        elif e.get("event") == "up" and down.get(robot) and down[robot][-1][1] == math.inf:
            down[robot][-1][1] = float(e["t_s"])
    findings = []
    for robot in plan["robots"]:
        held = robot.get("down")  # down at the parent's T, carried over
        if held is None:
            continue
        if not (isinstance(held, list) and len(held) == 2 and _time(held[0])
                and (held[1] is None or _time(held[1]))):  # fmt: skip
            findings.append(
                Finding(
                    "format",
                    f"{robot['id']}.down",
                    f"must be [down_s, up_s or null], got {held!r}"[:120],
                )  # fmt: skip
            )
            continue
        up = math.inf if held[1] is None else float(held[1])
        down.setdefault(str(robot["id"]), []).append([float(held[0]), up])
    for robot in plan["robots"]:
        for i, step in enumerate(robot["route"]):
            where = f"{robot['id']} step {i} ({step['zone']})"
            start, end = float(step["start_s"]), float(step["end_s"])
            if start < at - TIME_TOL_S:
                findings.append(
                    Finding("timing", where, f"starts at {start:.3f} s, before at_s {at:g} s")
                )
            for apple in step["picks"]:
                if apple in done:
                    findings.append(Finding("done", apple, f"done, but picked again at {where}"))
            for d0, d1 in down.get(str(robot["id"]), []):
                # Known at T: a robot down by then (until its up, read even after T).
                if d0 > at + TIME_TOL_S:
                    continue
                if start < d1 - TIME_TOL_S and end > d0 + TIME_TOL_S and d1 > at:
                    back = "no up" if d1 == math.inf else f"up at {d1:g} s"
                    findings.append(
                        Finding(
                            "down",
                            where,
                            f"works {start:.1f}..{end:.1f} s while down (down at {d0:g} s, {back})",
                        )
                    )
    return findings


def _check_parent(
    plan: dict[str, Any], parent_dir: Path
) -> tuple[list[Finding], dict[str, Any] | None]:
    path = parent_dir / "plan.json"
    if file_sha256(path) != plan["parent"]["plan_sha256"]:
        return [
            Finding(
                "parent",
                str(parent_dir),
                "plan.json does not have the sha256 the continuation records",
            )
        ], None
    try:
        parent = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        return [Finding("parent", str(parent_dir), f"cannot read: {exc}")], None
    problems = structure_problems(parent, full=True) if isinstance(parent, dict) else []
    if not isinstance(parent, dict) or problems:
        why = problems[0] if problems else f"a JSON {type(parent).__name__}, not an object"
        return [Finding("parent", str(parent_dir), f"plan.json is not a plan: {why}")], None
    findings = []
    mine = {str(a["id"]): a["xyz"] for a in plan["apples"]}
    for a in parent.get("apples", []):
        there = mine.get(str(a.get("id")))
        if there is None:
            findings.append(Finding("parent", str(a.get("id")), "apple of the parent is missing"))
        elif max(abs(float(p) - float(q)) for p, q in zip(there, a["xyz"], strict=True)) > 1e-6:
            findings.append(
                Finding("parent", str(a.get("id")), "apple moved from the parent's place")
            )
    if sorted(str(r["id"]) for r in parent.get("robots", [])) != sorted(
        str(r["id"]) for r in plan["robots"]
    ):
        findings.append(Finding("parent", "robots", "the parent has other robots"))
    return findings, parent


def parent_folder(plan: dict[str, Any], plan_dir: Path, given: Path | None) -> Path | None:
    """The parent folder: ``given``, or ``parent.folder`` beside the plan when it is there."""
    if given is not None:
        return given
    name = plan["parent"].get("folder")
    if isinstance(name, str) and name and "/" not in name and name not in (".", ".."):
        beside = plan_dir.resolve().parent / name
        if (beside / "plan.json").is_file() and beside.resolve() != plan_dir.resolve():
            return beside
    return None


def check_continuation(
    plan: dict[str, Any], plan_dir: Path, parent_dir: Path | None = None
) -> list[Finding]:
    """Findings of a continuation's rules (see the module docstring)."""
    if "parent" not in plan or "done" not in plan:
        return [Finding("format", "plan", "a continuation needs both 'parent' and 'done'")]
    events_path = plan_dir / EVENTS_FILE
    if not events_path.is_file():
        return [Finding("events", EVENTS_FILE, "missing beside plan.json")]
    findings = []
    if file_sha256(events_path) != plan["parent"]["events_sha256"]:
        findings.append(Finding("events", EVENTS_FILE, "does not have the sha256 the plan records"))
    events, bad = _events(events_path)
    findings += bad
    parent = None
    folder = parent_folder(plan, plan_dir, parent_dir)
    if folder is not None:
        more, parent = _check_parent(plan, folder)
        findings += more
    findings += _check_done(plan, events, parent)
    findings += _check_routes(plan, events)
    return findings
