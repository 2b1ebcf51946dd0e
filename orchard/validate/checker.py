"""Entry points: validate a plan folder, or a plan already in memory.

First the plan's structure (:mod:`orchard.plan_reader`: keys, types, finite
numbers); a plan with structural problems gets only those findings, since the
rules cannot be checked on it. Then every rule; the geometry questions of the
moves and arm approaches are answered together (:mod:`orchard.validate.queries`),
in this process or, given an ``engine``, on its workers: the findings are the same.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import trimesh

from orchard.engine import Engine, LocalEngine
from orchard.errors import InputError
from orchard.plan_reader import plan_obstacles_file, read_plan, structure_problems
from orchard.validate.aisles import check_lanes
from orchard.validate.arm import ArmSummary, check_arm
from orchard.validate.base import check_base
from orchard.validate.continuation import check_continuation, is_continuation, parent_folder
from orchard.validate.coverage import check_coverage, check_reach
from orchard.validate.findings import Finding
from orchard.validate.lift import check_lift
from orchard.validate.moves import check_moves, check_rows
from orchard.validate.pieces import check_digest, check_pieces
from orchard.validate.queries import QueryBook, answer_measured, answer_task, resolve
from orchard.validate.robots import (
    check_figures,
    check_pick_reach,
    reference_robots,
)
from orchard.validate.safety import check_safety
from orchard.validate.timing import check_timing
from orchard.validate.wood import WoodIndex, survey_file, survey_mesh


@dataclass(frozen=True)
class Report:
    """Every finding, and what the arm sweep saw (None when the plan's structure was
    broken and no rule was checked)."""

    findings: list[Finding] = field(default_factory=list)
    arm: ArmSummary | None = None
    parent_unchecked: bool = False  # a continuation whose parent folder was not found

    def summary_lines(self) -> list[str]:
        lines = [] if self.arm is None else [str(self.arm)]
        if self.parent_unchecked:
            lines.append("parent not checked (its folder is not beside the plan: --parent DIR)")
        return lines


def _check_metrics(plan: dict[str, Any]) -> list[Finding]:
    m = plan["metrics"]
    findings = []
    if m["zones"] != len(plan["zones"]):
        findings.append(
            Finding("metrics", "zones", f"{m['zones']} but {len(plan['zones'])} listed")
        )
    if m["zones_lower_bound"] > m["zones"]:
        findings.append(Finding("metrics", "zones_lower_bound", "exceeds the number of zones"))
    if m["makespan_lower_bound_s"] > m["makespan_s"] + 1e-6:
        findings.append(Finding("metrics", "makespan_lower_bound_s", "exceeds the makespan"))
    return findings


def check_plan(
    plan: Any,
    obstacles: trimesh.Trimesh | WoodIndex,
    *,
    robot_file: str | Path | None = None,
    engine: Engine | None = None,
) -> Report:
    """The :class:`Report` for a plan (as loaded from JSON) against its obstacle mesh
    (a mesh, or the pieces of an obstacle file: :func:`orchard.validate.wood.survey_file`).
    ``robot_file`` (a path or catalog name): the robot every plan robot must match;
    by default each robot's ``model`` is looked up in the catalog. ``engine``: where the
    geometry questions run (default: this process)."""
    problems = structure_problems(plan, full=True)
    if problems:
        return Report([Finding(p.kind, p.where, p.message) for p in problems])
    return _check_rules(plan, obstacles, robot_file, engine)


def _check_rules(
    plan: dict[str, Any],
    obstacles: trimesh.Trimesh | WoodIndex,
    robot_file: str | Path | None,
    engine: Engine | None,
) -> Report:
    references = reference_robots(plan, robot_file)  # a bad robot file: before any work
    book = QueryBook()
    moves = check_moves(plan, book)
    arm_pending, arm_questions = check_arm(plan, book)
    if not isinstance(obstacles, WoodIndex):
        obstacles = survey_mesh(obstacles.vertices, obstacles.faces)
    wood = obstacles
    before: list[Finding] = []
    after: list[Finding] = []

    def other_rules() -> None:  # the rules without wood, while the workers answer
        before.extend(check_pieces(plan, wood))
        before.extend(check_figures(plan, references))
        before.extend(check_coverage(plan))
        before.extend(check_reach(plan))
        before.extend(check_pick_reach(plan))
        before.extend(check_lift(plan))
        before.extend(check_base(plan))
        after.extend(check_rows(plan))
        after.extend(check_timing(plan))
        after.extend(check_safety(plan))
        after.extend(check_lanes(plan))
        after.extend(_check_metrics(plan))

    # the smallest clearance of the approaches is reported: measured however far
    answers = answer_measured(
        book.queries(), obstacles, engine, needed=arm_questions.indices, meanwhile=other_rules
    )
    findings = before + resolve(moves, answers) + resolve(arm_pending, answers) + after
    return Report(findings, arm_questions.summary(answers.distances))


def validate_plan_data(
    plan: Any,
    obstacles: trimesh.Trimesh | WoodIndex,
    *,
    robot_file: str | Path | None = None,
    engine: Engine | None = None,
) -> list[Finding]:
    """Every finding for a plan (as loaded from JSON) against its obstacle mesh."""
    return check_plan(plan, obstacles, robot_file=robot_file, engine=engine).findings


def read_wood(plan_dir: str | Path, plan: dict[str, Any], *, pieces: bool = True) -> WoodIndex:
    """The wood of the obstacle file the plan names: its pieces (``pieces=False``: the
    whole file as one piece); a file of another kind than orchard's PLY is read whole."""
    path = plan_obstacles_file(plan_dir, plan)
    wood = survey_file(path, pieces=pieces)
    if wood is not None:
        return wood
    from orchard.world.export import read_obstacles

    mesh = read_obstacles(path)
    return survey_mesh(mesh.vertices, mesh.faces)


def check_plan_folder(
    plan_dir: str | Path,
    *,
    robot_file: str | Path | None = None,
    parent_dir: str | Path | None = None,
    engine: Engine | None = None,
    pieces: bool = True,
) -> Report:
    """Re-check ``plan_dir/plan.json`` against the obstacle file it names, and a
    continuation's own rules (against ``parent_dir``, or its parent folder beside it).
    ``engine``: where the geometry questions run (default: this process); ``pieces``:
    ask the obstacle file's per-tree pieces (False: the whole file; the same findings).
    A folder without a readable plan or obstacle file raises
    :class:`~orchard.errors.InputError`."""
    plan = read_plan(plan_dir)
    if parent_dir is not None and not (Path(parent_dir) / "plan.json").is_file():
        raise InputError("--parent: no plan here (plan.json is missing)", parent_dir)
    problems = structure_problems(plan, full=True)
    if problems:  # do not read a mesh the plan may not even name
        return Report([Finding(p.kind, p.where, p.message) for p in problems])
    if isinstance(engine, LocalEngine):  # the workers' import goes on while the wood is read
        engine.prepare(answer_task)
    wood = read_wood(plan_dir, plan, pieces=pieces)
    report = _check_rules(plan, wood, robot_file, engine)
    digest = check_digest(plan, plan_obstacles_file(plan_dir, plan))
    report = Report(digest + report.findings, report.arm)
    if is_continuation(plan):
        given = None if parent_dir is None else Path(parent_dir)
        more = check_continuation(plan, Path(plan_dir), given)
        found = "parent" in plan and parent_folder(plan, Path(plan_dir), given) is not None
        return Report(report.findings + more, report.arm, parent_unchecked=not found)
    if parent_dir is not None:
        return Report(
            [*report.findings, Finding("parent", "plan", "--parent given, but no continuation")],
            report.arm,
        )
    return report


def validate_plan(
    plan_dir: str | Path, *, robot_file: str | Path | None = None, engine: Engine | None = None
) -> list[Finding]:
    """Every finding for ``plan_dir/plan.json`` (``engine``: see :func:`check_plan_folder`)."""
    return check_plan_folder(plan_dir, robot_file=robot_file, engine=engine).findings
