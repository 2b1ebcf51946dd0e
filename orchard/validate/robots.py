"""The robot figures a plan records, checked against the robot file; picks against reach.

A plan records per robot the figures its checks use (``reach_m``,
``arm_radius_m``, ``stem_allowance_m``, speeds, ``pick_s``...). They are
checked against the robot file when the plan's ``model`` is a catalog name, or
against the file given with ``orchard validate --robot FILE``; a model that is
neither is a finding (its figures cannot be trusted). Whatever the robot file,
every pick is checked against the recorded ``reach_m``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from orchard.catalog import catalog_names
from orchard.fleet.robot import Robot
from orchard.fleet.robot_file import load_robot
from orchard.validate.coverage import distances_m
from orchard.validate.findings import Finding

FIGURE_TOL = 1e-8  # the plan rounds to 9 decimals
REACH_TOL_M = 1e-6
# The longest stem allowance (sphere-centre stop short of the apple surface) and the
# largest apple radius the validator accepts: larger values would leave most of an
# approach unchecked and so hide an arm through wood.
STEM_ALLOWANCE_MAX_M = 0.25
APPLE_RADIUS_MAX_M = 0.1

# plan key -> Robot field. Each is compared with the robot file; a key the plan does not
# give is a finding (the checks that use it would otherwise fall back to a default or be
# skipped), except in plans from before the key was written (see _WRITTEN_SINCE).
FIGURES = {
    "reach_m": "reach_m",
    "arm_radius_m": "arm_radius_m",
    "arm_clearance_m": "arm_clearance_m",
    "shoulder_radius_m": "shoulder_radius_m",
    "clearance_m": "clearance_m",
    "shoulder_speed_m_s": "shoulder_speed_m_s",
    "drive_speed_m_s": "drive_speed_m_s",
    "arm_speed_m_s": "arm_speed_m_s",
    "pick_s": "pick_s",
    "safety_distance_m": "safety_distance_m",
    "setup_s": "zone_setup_s",
    "lift_min_m": "lift_min_m",
    "lift_max_m": "lift_max_m",
    "base_length_m": "base_length_m",
}
# keys later plans always write; a plan that gives any of them must give all
_WRITTEN_SINCE = ("lift_min_m", "lift_max_m", "base_length_m")


def reference_robots(plan: dict[str, Any], robot_file: str | Path | None) -> list[Robot | None]:
    """The robot file each plan robot is checked against (None: unknown model).
    A bad ``robot_file`` raises :class:`~orchard.errors.InputError`."""
    if robot_file is not None:
        given = load_robot(Path(robot_file))
        return [given for _ in plan["robots"]]
    catalog = set(catalog_names("robots"))
    loaded: dict[str, Robot] = {}
    out: list[Robot | None] = []
    for robot in plan["robots"]:
        model = robot["model"]
        if model in catalog and model not in loaded:
            loaded[model] = load_robot(model)
        out.append(loaded.get(model))
    return out


def check_figures(plan: dict[str, Any], references: list[Robot | None]) -> list[Finding]:
    findings: list[Finding] = []
    for robot, ref in zip(plan["robots"], references, strict=True):
        rid = robot["id"]
        if ref is None:
            findings.append(
                Finding(
                    "robot",
                    rid,
                    f"unknown robot model {robot['model']!r}: not in the robot catalog "
                    "(give --robot FILE to check its figures)",
                )
            )
        else:
            if robot["model"] != ref.name:
                findings.append(
                    Finding(
                        "robot", rid, f"model {robot['model']!r} but the robot file is {ref.name!r}"
                    )
                )
            recent = any(k in robot for k in _WRITTEN_SINCE)
            for key, field in FIGURES.items():
                want = float(getattr(ref, field))
                if key not in robot:
                    if recent or key not in _WRITTEN_SINCE:
                        findings.append(
                            Finding("robot", rid, f"gives no {key} (the robot file says {want})")
                        )
                    continue
                value = float(robot[key])
                if abs(value - want) > FIGURE_TOL * max(1.0, abs(want)):
                    findings.append(
                        Finding("robot", rid, f"{key} {value} but the robot file says {want}")
                    )
        stem = float(robot["stem_allowance_m"])
        if stem > STEM_ALLOWANCE_MAX_M:
            findings.append(
                Finding(
                    "robot",
                    rid,
                    f"stem_allowance_m {stem} m is longer than {STEM_ALLOWANCE_MAX_M} m",
                )
            )
        if float(plan["beta_m"]) / 2.0 > float(robot["reach_m"]) + REACH_TOL_M:
            findings.append(
                Finding(
                    "reach",
                    rid,
                    f"beta_m / 2 = {plan['beta_m'] / 2} m > reach_m {robot['reach_m']}",
                )
            )
    for apple in plan["apples"]:
        radius = float(apple.get("radius_m", 0.0))
        if radius > APPLE_RADIUS_MAX_M:
            findings.append(
                Finding(
                    "apple",
                    apple["id"],
                    f"radius_m {radius} m is larger than {APPLE_RADIUS_MAX_M} m",
                )
            )
    return findings


def check_pick_reach(plan: dict[str, Any]) -> list[Finding]:
    """Every picked apple within the picking robot's recorded ``reach_m`` of the zone centre."""
    findings: list[Finding] = []
    xyz = {a["id"]: a["xyz"] for a in plan["apples"]}
    centers = {z["id"]: z["center"] for z in plan["zones"]}
    for robot in plan["robots"]:
        reach = float(robot["reach_m"])
        for step in robot["route"]:
            center = centers.get(step["zone"])
            if center is None:
                continue
            picked = [a for a in step["picks"] if a in xyz]
            d = distances_m(center, [xyz[a] for a in picked])
            for k in np.flatnonzero(d > reach + REACH_TOL_M):
                findings.append(
                    Finding(
                        "reach",
                        picked[k],
                        f"{d[k]:.4f} m from the shoulder at {step['zone']} > "
                        f"reach_m {reach} of {robot['id']}",
                    )
                )
    return findings
