"""Coverage and reach: every apple exactly once, every pick within beta/2."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np

from orchard.validate.findings import Finding

REACH_TOL_M = 1e-6


def check_coverage(plan: dict[str, Any]) -> list[Finding]:
    findings: list[Finding] = []
    apple_ids = [a["id"] for a in plan["apples"]]
    known = set(apple_ids)
    seen: Counter[str] = Counter()
    for robot in plan["robots"]:
        for step in robot["route"]:
            seen.update(step["picks"])
    for entry in plan.get("done", []):  # a continuation: apples picked or missing already
        seen[entry["apple"]] += 1
    for entry in plan["unreachable"]:
        seen[entry["apple"]] += 1
        if not str(entry.get("reason", "")).strip():
            findings.append(Finding("coverage", entry["apple"], "unreachable without a reason"))
    for apple in apple_ids:
        count = seen.get(apple, 0)
        if count == 0:
            findings.append(
                Finding("coverage", apple, "never picked, not done and not listed unreachable")
            )
        elif count > 1:
            findings.append(Finding("coverage", apple, f"appears {count} times"))
    for apple in sorted(set(seen) - known):
        findings.append(Finding("coverage", apple, "picked but not an apple of the world"))
    if len(apple_ids) != len(known):
        findings.append(Finding("format", "apples", "duplicate apple ids"))
    for kind, items in (("zone", plan["zones"]), ("robot", plan["robots"])):
        twice = sorted(k for k, n in Counter(str(i["id"]) for i in items).items() if n > 1)
        if twice:
            named = ", ".join(map(repr, twice[:5])) + (" ..." if len(twice) > 5 else "")
            findings.append(Finding("format", f"{kind}s", f"duplicate {kind} ids: {named}"))
    if plan["world"].get("apples") != len(apple_ids):
        findings.append(Finding("format", "world.apples", "does not match the apple list"))
    return findings


def distances_m(center: Any, points: list[Any]) -> np.ndarray:
    """Distances from ``center`` to each of ``points`` (``[x, y, z]`` lists), one pass."""
    if not points:
        return np.zeros(0)
    diff = np.asarray(points, dtype=float).reshape(-1, 3) - np.asarray(center, dtype=float)
    return np.sqrt(np.einsum("ij,ij->i", diff, diff))


def check_reach(plan: dict[str, Any]) -> list[Finding]:
    findings: list[Finding] = []
    radius = float(plan["beta_m"]) / 2.0
    xyz = {a["id"]: a["xyz"] for a in plan["apples"]}
    zones = {z["id"]: z for z in plan["zones"]}
    for zone in plan["zones"]:
        known = [a for a in zone["apples"] if a in xyz]
        d = distances_m(zone["center"], [xyz[a] for a in known])
        for k in np.flatnonzero(d > radius + REACH_TOL_M):
            message = f"{d[k]:.4f} m from centre of {zone['id']} > {radius} m"
            findings.append(Finding("reach", known[k], message))
    for robot in plan["robots"]:
        for i, step in enumerate(robot["route"]):
            where = f"{robot['id']} step {i}"
            zone = zones.get(step["zone"])
            if zone is None:
                findings.append(Finding("format", where, f"unknown zone {step['zone']!r}"))
                continue
            members = set(zone["apples"])
            for apple in step["picks"]:
                if apple not in members:
                    findings.append(
                        Finding("reach", apple, f"picked at {zone['id']} but not one of its apples")
                    )
    return findings
