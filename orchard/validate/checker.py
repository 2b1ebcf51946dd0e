"""Entry points: validate a plan folder, or a plan already in memory."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import trimesh

from orchard.errors import InputError
from orchard.validate.coverage import check_coverage, check_reach
from orchard.validate.findings import Finding
from orchard.validate.moves import check_moves, check_rows
from orchard.validate.safety import check_safety
from orchard.validate.sweep import MeshSweeper
from orchard.validate.timing import check_timing
from orchard.world.export import read_obstacles

REQUIRED = ("format", "world", "beta_m", "apples", "zones", "robots", "unreachable", "metrics")
METRICS = (
    "zones",
    "zones_lower_bound",
    "shoulder_moves",
    "shoulder_m",
    "arm_m",
    "makespan_s",
    "makespan_lower_bound_s",
)


def _check_format(plan: dict[str, Any]) -> list[Finding]:
    findings = [Finding("format", key, "missing") for key in REQUIRED if key not in plan]
    if findings:
        return findings
    if plan["format"] != "orchard-plan/1":
        findings.append(Finding("format", "format", f"unknown format {plan['format']!r}"))
    findings += [
        Finding("format", f"metrics.{k}", "missing") for k in METRICS if k not in plan["metrics"]
    ]
    return findings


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


def validate_plan_data(plan: dict[str, Any], obstacles: trimesh.Trimesh) -> list[Finding]:
    """Every finding for a plan (as loaded from JSON) against its obstacle mesh."""
    findings = _check_format(plan)
    if findings:
        return findings
    findings += check_coverage(plan)
    findings += check_reach(plan)
    findings += check_moves(plan, MeshSweeper(obstacles))
    findings += check_rows(plan)
    findings += check_timing(plan)
    findings += check_safety(plan)
    findings += _check_metrics(plan)
    return findings


def validate_plan(plan_dir: str | Path) -> list[Finding]:
    """Re-check ``plan_dir/plan.json`` against the obstacle file it names."""
    plan_dir = Path(plan_dir)
    plan_path = plan_dir / "plan.json"
    if not plan_path.is_file():
        raise InputError("no plan.json in this folder", plan_dir)
    try:
        plan = json.loads(plan_path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid JSON: {exc}", plan_path) from None
    if not isinstance(plan, dict):
        raise InputError("the plan is not a JSON object", plan_path)
    name = plan.get("obstacles")
    if not isinstance(name, str):
        raise InputError("the plan names no obstacle file ('obstacles')", plan_path)
    obstacle_path = plan_dir / name
    if not obstacle_path.is_file():
        raise InputError("obstacle file not found", obstacle_path)
    return validate_plan_data(plan, read_obstacles(obstacle_path))
