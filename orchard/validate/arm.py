"""The arm's straight approach to every picked apple, swept against the obstacle mesh.

For each pick the arm is a sphere of the robot's ``arm_radius_m`` swept from the
zone centre (the shoulder) straight towards the apple's centre, stopping
``stem_allowance_m + radius_m`` short of it (the plan's recorded allowance, measured
from the apple's surface; an apple without ``radius_m`` counts as a point, which
checks a longer sweep). The validator measures the distance from that segment to the
mesh surface with python-fcl (against the pieces of the mesh that can be nearest,
:mod:`orchard.validate.wood`); the arm's clearance is that distance minus ``arm_radius_m``.

Clearance. The plan records each robot's ``arm_clearance_m``: the margin every
planned approach keeps from the wood beyond the arm's radius. The obstacle file's
branch meshes are inscribed in the capsules the planner checked
(``orchard/world/export.py``), so a planned approach clears the file's wood by at least
that margin; an approach closer than ``arm_clearance_m`` (less a numerical tolerance of
the distance query, ``ARM_TOLERANCE_M``) is an ``arm`` finding, and one whose path
crosses the wood surface (clearance ``-arm_radius_m``) always is. A plan without
``arm_clearance_m`` (written before the field existed) is held to no contact.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from orchard.validate.findings import Finding
from orchard.validate.queries import LaterAll, Pending, QueryBook

ARM_TOLERANCE_M = 1e-6  # numerical tolerance of the distance queries
# Approach distances are measured up to this much beyond the finding's threshold (the
# arm's radius and clearance); farther ones make no finding and are not measured. The
# smallest clearance is reported, and planned approaches keep the clearance with little
# to spare, so it lies within this; when no approach does, all are measured after all
# (:func:`orchard.validate.queries.answer_measured`).
ARM_MEASURED_BEYOND_M = 0.05


@dataclass(frozen=True)
class ArmSummary:
    """What the arm sweep saw: approaches swept, the smallest clearance (``inf`` when
    none) and the smallest clearance any robot promised (its ``arm_clearance_m``)."""

    approaches: int
    min_clearance_m: float
    required_clearance_m: float

    def __str__(self) -> str:
        if self.approaches == 0:
            return "arm: no approaches to sweep"
        if self.min_clearance_m == float("inf"):
            return f"arm: {self.approaches} approaches swept, no wood"
        return (
            f"arm: {self.approaches} approaches swept, smallest clearance "
            f"{self.min_clearance_m:.4f} m (required {self.required_clearance_m:.4f} m)"
        )


def approach_ends(
    center: np.ndarray, apples: np.ndarray, apple_radius_m: np.ndarray, stem_allowance_m: float
) -> np.ndarray:
    """Where the swept sphere's centre path ends for each apple ``(n, 3)`` picked from the
    shoulder at ``center``: towards the apple, ``stem_allowance_m + apple_radius_m``
    short of its centre (at the shoulder when the apple is closer than that)."""
    d = apples - center
    dist = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    keep = dist - stem_allowance_m - apple_radius_m
    far = keep > 0.0
    scale = np.where(far, keep / np.where(far, dist, 1.0), 0.0)
    return np.where(far[:, None], center + d * scale[:, None], center)


def _approach(
    where: str, apple_id: str, distance: float, *, arm_r: float, required: float, tol: float
) -> Finding | None:
    clearance = distance - arm_r
    if clearance >= required - tol:
        return None
    if distance <= 0.0:
        problem = f"{where} goes through wood"
    elif clearance < 0.0:
        problem = f"{where} reaches {-clearance:.4f} m into wood"
    else:
        problem = (
            f"{where} passes {clearance:.4f} m from wood, closer than the "
            f"robot's arm clearance {required} m"
        )
    return Finding("arm", apple_id, problem)


def _approaches(
    where: str, apple_ids: list[str], distances: np.ndarray, *, arm_r: float, required: float,
    tol: float,
) -> list[Finding]:  # fmt: skip
    """The findings of one step's approaches (:func:`_approach` of each too close)."""
    close = np.flatnonzero(distances - arm_r < required - tol)
    found = [_approach(where, apple_ids[k], float(distances[k]), arm_r=arm_r,
                       required=required, tol=tol) for k in close.tolist()]  # fmt: skip
    return [f for f in found if f is not None]


@dataclass(frozen=True)
class ArmQuestions:
    """Which distance questions are approaches, the arm radius of each (``arm_r``), and
    the smallest ``arm_clearance_m`` of the robots (inf without robots)."""

    indices: np.ndarray
    arm_r: np.ndarray
    required_min: float

    def summary(self, distances: np.ndarray) -> ArmSummary:
        n = len(self.indices)
        if n == 0:
            return ArmSummary(0, float("inf"), 0.0)
        smallest = float(np.min(distances[self.indices] - self.arm_r))
        return ArmSummary(n, smallest, self.required_min)


def check_arm(
    plan: dict[str, Any], book: QueryBook, tolerance_m: float = ARM_TOLERANCE_M
) -> tuple[list[Pending], ArmQuestions]:
    """Every pick's approach asked of ``book``; its findings once answered."""
    findings: list[Pending] = []
    apples = {a["id"]: a for a in plan["apples"]}
    centers = {z["id"]: np.asarray(z["center"], dtype=np.float64) for z in plan["zones"]}
    indices: list[np.ndarray] = []
    radii: list[np.ndarray] = []
    required_min = float("inf")
    for robot in plan["robots"]:
        arm_r = float(robot["arm_radius_m"])
        stem = float(robot["stem_allowance_m"])
        required = float(robot.get("arm_clearance_m", 0.0))
        required_min = min(required_min, required)
        for step in robot["route"]:
            center = centers.get(step["zone"])
            if center is None:
                continue
            where = f"approach from {step['zone']} ({robot['id']})"
            picked = [apples[a] for a in step["picks"] if a in apples]
            if not picked:
                continue
            xyz = np.array([a["xyz"] for a in picked], dtype=np.float64).reshape(-1, 3)
            radius = np.array([float(a.get("radius_m", 0.0)) for a in picked])
            ends = approach_ends(center, xyz, radius, stem)
            below_m = arm_r + required + ARM_MEASURED_BEYOND_M
            index = book.ask_distances(center, ends, below_m=below_m)
            indices.append(index)
            radii.append(np.full(len(index), arm_r))
            ids = [a["id"] for a in picked]
            make = partial(_approaches, where, ids, arm_r=arm_r, required=required, tol=tolerance_m)
            findings.append(LaterAll("distance", index, make))
    questions = ArmQuestions(
        np.concatenate(indices) if indices else np.zeros(0, dtype=np.int64),
        np.concatenate(radii) if radii else np.zeros(0),
        required_min,
    )
    return findings, questions
