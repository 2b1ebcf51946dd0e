"""Plan folders for the exporter tests: a hand-made one with hand-checked times, a real
planned stick-tree block, and a continuation (``parent``/``done``) made from it."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_json
from orchard.world import Row, Tree, World, write_obstacles

# --- the hand-made plan ------------------------------------------------------------------
# One robot. Step 0: from the depot (0, 0, 1) drive 2 m to its base (2, 0) at 1 m/s (2 s),
# then the shoulder rises 1 m to (2, 1, 1) at 0.5 m/s (2 s): the move ends at 4 s. The arm
# (0.5 m/s) goes 0.5 m to apple a0 (2, 1.5, 1): there at 5 s, picked (3 s) at 8 s; 0.5 m to
# a1 (2, 2, 1): 9 s, picked at 12 s; 1 m back: 14 s. Step 1 waits 6 s (14 -> 20), moves
# 1 m up (2 s, 22 s), picks a2 (2, 1, 2.5) 0.5 m away: at 23 s, picked 26 s, back 27 s.
# a3 is unreachable.
HAND_PICKS = {"a0": (5.0, 8.0), "a1": (9.0, 12.0), "a2": (23.0, 26.0)}


def _hand_robot() -> dict[str, Any]:
    step0 = {
        "zone": "t0-z0",
        "unit": "t0:south",
        "base": [2.0, 0.0],
        "move": {
            "path": [[0.0, 0.0, 1.0], [2.0, 0.0, 1.0], [2.0, 1.0, 1.0]],
            "length_m": 3.0,
            "shoulder_m": 1.0,
            "drive_m": 2.0,
            "time_s": 4.0,
            "status": "drive",
        },
        "picks": ["t0-a0", "t0-a1"],
        "arm_m": 2.0,
        "start_s": 0.0,
        "end_s": 14.0,
    }
    step1 = {
        "zone": "t0-z1",
        "unit": "t0:south",
        "base": [2.0, 0.0],
        "move": {
            "path": [[2.0, 1.0, 1.0], [2.0, 1.0, 2.0]],
            "length_m": 1.0,
            "shoulder_m": 1.0,
            "drive_m": 0.0,
            "time_s": 2.0,
            "status": "straight",
        },
        "picks": ["t0-a2"],
        "arm_m": 1.0,
        "start_s": 20.0,
        "end_s": 27.0,
    }
    return {
        "id": "r0",
        "model": "test-arm",
        "depot": [0.0, 0.0, 1.0],
        "reach_m": 1.0,
        "arm_radius_m": 0.04,
        "stem_allowance_m": 0.1,
        "shoulder_radius_m": 0.1,
        "shoulder_speed_m_s": 0.5,
        "drive_speed_m_s": 1.0,
        "arm_speed_m_s": 0.5,
        "pick_s": 3.0,
        "route": [step0, step1],
        "finish_s": 27.0,
    }


def hand_plan() -> dict[str, Any]:
    apples = [
        {"id": "t0-a0", "tree": "t0", "xyz": [2.0, 1.5, 1.0], "radius_m": 0.04},
        {"id": "t0-a1", "tree": "t0", "xyz": [2.0, 2.0, 1.0], "radius_m": 0.04},
        {"id": "t0-a2", "tree": "t0", "xyz": [2.0, 1.0, 2.5], "radius_m": 0.04},
        {"id": "t0-a3", "tree": "t0", "xyz": [2.0, 3.0, 4.0], "radius_m": 0.04},
    ]
    zones = [
        {"id": "t0-z0", "tree": "t0", "side": "south", "center": [2.0, 1.0, 1.0]},
        {"id": "t0-z1", "tree": "t0", "side": "south", "center": [2.0, 1.0, 2.0]},
    ]
    zones[0]["apples"] = ["t0-a0", "t0-a1"]
    zones[1]["apples"] = ["t0-a2"]
    metrics = {
        "zones": 2,
        "zones_lower_bound": 1,
        "shoulder_moves": 2,
        "shoulder_m": 2.0,
        "arm_m": 3.0,
        "makespan_s": 27.0,
        "makespan_lower_bound_s": 20.0,
    }
    return {
        "format": "orchard-plan/1",
        "world": {"name": "hand", "trees": 1, "apples": 4},
        "beta_m": 2.0,
        "obstacles": "obstacles.ply",
        "apples": apples,
        "zones": zones,
        "robots": [_hand_robot()],
        "unreachable": [{"apple": "t0-a3", "tree": "t0", "reason": "test"}],
        "metrics": metrics,
    }


def write_folder(plan: dict[str, Any], folder: Path, mesh: trimesh.Trimesh | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "plan.json").write_text(json.dumps(plan), encoding="utf-8")
    wood = mesh if mesh is not None else trimesh.creation.box(extents=(0.2, 0.2, 3.0))
    wood.export(folder / "obstacles.ply")
    return folder


# --- a real plan ---------------------------------------------------------------------------


def stick_block(rows: int = 2, per_row: int = 3, apples: int = 8, seed: int = 3) -> World:
    """Trunks with two side branches, ``rows`` rows of ``per_row`` trees."""
    rng = np.random.default_rng(seed)
    trees, row_list = [], []
    for r in range(rows):
        ids = []
        for j in range(per_row):
            base = np.array([j * 2.5, r * 3.5, 0.0])
            p0 = base + np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.8]])
            p1 = base + np.array([[0.0, 0.0, 2.8], [0.4, 0.3, 1.5], [-0.4, -0.3, 2.2]])
            fruit = base + rng.uniform([-0.4, -0.4, 0.6], [0.4, 0.4, 2.6], size=(apples, 3))
            tid = f"t{r * per_row + j}"
            radii = np.array([0.05, 0.02, 0.02])
            trees.append(Tree(tid, base, fruit, np.array([0.04]), p0, p1, radii, row=r))
            ids.append(tid)
        row_list.append(Row(r, r * 3.5, 0.0, (per_row - 1) * 2.5, tuple(ids)))
    return World("sticks", tuple(trees), tuple(row_list), 3.5, 2.5, 5.0)


def write_block_plan(robot: Robot, folder: Path) -> Path:
    world = stick_block()
    plan = plan_world(world, robot, PlanParams(fleet=2))
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "plan.json").write_text(plan_json(plan), encoding="utf-8")
    write_obstacles(world, folder / "obstacles.ply")
    return folder


def continuation(plan: dict[str, Any]) -> dict[str, Any]:
    """``plan`` continued after robot r0's first step: its picks are ``done`` (the last one
    as ``missing``), the step is gone and r0 starts from that zone's centre."""
    new = copy.deepcopy(plan)
    r0 = new["robots"][0]
    first = r0["route"].pop(0)
    at_s = first["end_s"]
    done = [
        {"apple": a, "robot": "r0", "t_s": at_s - 1.0, "event": "picked"} for a in first["picks"]
    ]
    done[-1]["event"] = "missing"
    r0["depot"] = first["move"]["path"][-1]
    new["parent"] = {"plan_sha256": "0" * 64, "at_s": at_s, "events_sha256": "0" * 64}
    new["done"] = done
    for r in new["robots"][1:]:  # the other robots: the steps begun before at_s are done
        past = [s for s in r["route"] if s["start_s"] < at_s]
        r["route"] = r["route"][len(past) :]
        done += [
            {"apple": a, "robot": r["id"], "t_s": s["end_s"], "event": "picked"}
            for s in past
            for a in s["picks"]
        ]
    return new
