"""The arm's straight approach to every picked apple, swept against the obstacle mesh.

For each pick the arm is a sphere of the robot's ``arm_radius_m`` swept from the
zone centre (the shoulder) straight towards the apple's centre, stopping
``stem_allowance_m + radius_m`` short of it (the plan's recorded allowance, measured
from the apple's surface; an apple without ``radius_m`` counts as a point, which
checks a longer sweep). The validator measures the distance from that segment to the
mesh surface with python-fcl (one reused query object against one BVH of the whole
mesh); the arm's clearance is that distance minus ``arm_radius_m``.

Tolerance. ``orchard/world/export.py`` writes branches as low-poly meshes that
*circumscribe* the true capsules: the mesh lies outside the capsule surface by up to
``(TEMPLATE_MAX_NORM - 1) * r`` for a branch of radius ``r`` (the template's farthest
vertex, 1.159 r for 8 sectors and 2 rings per hemisphere). The planner checks the true
capsules, so an approach it accepted may come that much inside the mesh. The
validator accepts a clearance down to ``-ARM_TOLERANCE_M``: that excess for a branch of
``TESSELLATED_RADIUS_MAX_M`` (a bound on the radius of any tessellated branch or
trunk; the thickest in the catalog worlds is 0.067 m). Closer is a finding; an arm
whose path crosses the wood surface (clearance ``-arm_radius_m``) always is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from orchard.validate.findings import Finding
from orchard.validate.sweep import MeshSweeper
from orchard.world.export import RINGS, SECTORS, capsule_mesh_arrays

TESSELLATED_RADIUS_MAX_M = 0.08


def _template_max_norm() -> float:
    """How far (in radii) export's capsule mesh reaches beyond the capsule's axis segment."""
    verts, _ = capsule_mesh_arrays(
        np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), np.ones(1), SECTORS, RINGS
    )
    t = np.clip(verts[:, 2], 0.0, 1.0)
    return float(np.linalg.norm(verts - np.outer(t, [0.0, 0.0, 1.0]), axis=1).max())


TEMPLATE_MAX_NORM = _template_max_norm()
ARM_TOLERANCE_M = round((TEMPLATE_MAX_NORM - 1.0) * TESSELLATED_RADIUS_MAX_M, 6)


@dataclass(frozen=True)
class ArmSummary:
    """What the arm sweep saw: approaches swept, the smallest clearance (``inf`` when
    none), how many came closer than 0 but within the tolerance, and the tolerance."""

    approaches: int
    min_clearance_m: float
    within_tolerance: int
    tolerance_m: float

    def __str__(self) -> str:
        if self.approaches == 0:
            return "arm: no approaches to sweep"
        if self.min_clearance_m == float("inf"):
            return f"arm: {self.approaches} approaches swept, no wood"
        text = (
            f"arm: {self.approaches} approaches swept, smallest clearance "
            f"{self.min_clearance_m:.4f} m"
        )
        if self.within_tolerance:
            text += (
                f" ({self.within_tolerance} inside the mesh by at most the "
                f"{self.tolerance_m} m tessellation tolerance)"
            )
        return text


def approach_segment(
    center: np.ndarray, apple: np.ndarray, apple_radius_m: float, stem_allowance_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """The swept sphere's centre path: from the shoulder towards the apple, stopping
    ``stem_allowance_m + apple_radius_m`` short of its centre (at the shoulder when the
    apple is closer than that)."""
    d = apple - center
    dist = float(np.linalg.norm(d))
    keep = dist - stem_allowance_m - apple_radius_m
    end = center + d * (keep / dist) if keep > 0.0 else center
    return center, end


def check_arm(
    plan: dict[str, Any], sweeper: MeshSweeper, tolerance_m: float = ARM_TOLERANCE_M
) -> tuple[list[Finding], ArmSummary]:
    findings: list[Finding] = []
    apples = {a["id"]: a for a in plan["apples"]}
    centers = {z["id"]: np.asarray(z["center"], dtype=np.float64) for z in plan["zones"]}
    n, within, smallest = 0, 0, float("inf")
    for robot in plan["robots"]:
        arm_r = float(robot["arm_radius_m"])
        stem = float(robot["stem_allowance_m"])
        for step in robot["route"]:
            center = centers.get(step["zone"])
            if center is None:
                continue
            for apple_id in step["picks"]:
                apple = apples.get(apple_id)
                if apple is None:
                    continue
                xyz = np.asarray(apple["xyz"], dtype=np.float64)
                a, b = approach_segment(center, xyz, float(apple.get("radius_m", 0.0)), stem)
                distance = sweeper.segment_distance(a, b)
                clearance = distance - arm_r
                n += 1
                smallest = min(smallest, clearance)
                if clearance >= 0.0:
                    continue
                if clearance >= -tolerance_m:
                    within += 1
                    continue
                where = f"approach from {step['zone']} ({robot['id']})"
                if distance <= 0.0:
                    problem = f"{where} goes through wood"
                else:
                    problem = f"{where} reaches {-clearance:.4f} m into wood"
                findings.append(Finding("arm", apple_id, f"{problem} (tolerance {tolerance_m} m)"))
    return findings, ArmSummary(n, smallest, within, tolerance_m)
