"""Wood in the way: blocked straight moves become free detours; zone centres leave wood."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from plan_worlds import TRUNK_CENTER, detour_tree, trunk_tree

from orchard.fleet.robot import Robot
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_json, plan_to_dict
from orchard.validate import validate_plan
from orchard.world import Tree, single_tree_world, write_obstacles

SAMPLE_M = 0.002  # spacing of the points tested along a move segment


def wood_distance(points: np.ndarray, tree: Tree) -> np.ndarray:
    """Distance of each point to the nearest capsule surface of ``tree`` (< 0: inside)."""
    a, b, r = tree.branch_p0, tree.branch_p1, tree.branch_radius_m
    ab = b - a
    rel = points[:, None, :] - a[None]
    t = np.clip(np.einsum("pkj,kj->pk", rel, ab) / np.einsum("kj,kj->k", ab, ab), 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return (np.linalg.norm(points[:, None, :] - nearest, axis=2) - r[None]).min(axis=1)


def densify(path: np.ndarray) -> np.ndarray:
    pts = [path[:1]]
    for p, q in zip(path[:-1], path[1:], strict=True):
        n = max(2, int(np.ceil(np.linalg.norm(q - p) / SAMPLE_M)) + 1)
        pts.append(p + np.linspace(0.0, 1.0, n)[1:, None] * (q - p))
    return np.vstack(pts)


def planned(tree: Tree, robot: Robot, folder: Path) -> dict[str, Any]:
    """Plan a one-tree world; write the files the validator reads into ``folder``."""
    world = single_tree_world(tree.id, tree)
    plan = plan_world(world, robot)
    (folder / "plan.json").write_text(plan_json(plan), encoding="utf-8")
    write_obstacles(world, folder / "obstacles.ply")
    return plan_to_dict(plan)


@pytest.fixture(scope="module")
def detour_plan(ur5: Robot, tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    folder = tmp_path_factory.mktemp("detour")
    return planned(detour_tree(), ur5, folder), folder


@pytest.fixture(scope="module")
def trunk_plan(ur5: Robot, tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    folder = tmp_path_factory.mktemp("trunk")
    return planned(trunk_tree(), ur5, folder), folder


def test_blocked_move_becomes_a_longer_detour(detour_plan: tuple[dict, Path]) -> None:
    plan, _ = detour_plan
    tree = detour_tree()
    radius = plan["robots"][0]["shoulder_radius_m"]
    detours = [
        s["move"] for r in plan["robots"] for s in r["route"] if s["move"]["status"] == "detour"
    ]
    assert detours, "the trunk and cross branch block the straight move between the zones"
    assert plan["metrics"]["ompl_calls"] >= 1 and plan["metrics"]["blocked_moves"] >= 1
    for move in detours:
        path = np.array(move["path"])
        straight = np.array([path[0], path[-1]])
        assert len(path) >= 3
        assert wood_distance(densify(straight), tree).min() < radius  # straight line is blocked
        assert move["length_m"] > float(np.linalg.norm(path[-1] - path[0])) + 1e-3
        assert move["length_m"] == pytest.approx(
            float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), abs=1e-6
        )


def test_every_move_segment_is_free(detour_plan: tuple[dict, Path]) -> None:
    plan, _ = detour_plan
    tree = detour_tree()
    for robot in plan["robots"]:
        radius = robot["shoulder_radius_m"]
        for step in robot["route"]:
            clearance = wood_distance(densify(np.array(step["move"]["path"])), tree)
            assert clearance.min() >= radius - SAMPLE_M, step["zone"]


def test_detour_plan_validates(detour_plan: tuple[dict, Path]) -> None:
    assert validate_plan(detour_plan[1]) == []


def test_centre_inside_trunk_is_moved_out(trunk_plan: tuple[dict, Path]) -> None:
    plan, folder = trunk_plan
    tree = trunk_tree()
    # By construction every apple is 0.65 m from TRUNK_CENTER (their enclosing-ball
    # centre, within reach of all of them), and that point lies inside the trunk.
    d = np.linalg.norm(tree.apple_xyz - TRUNK_CENTER, axis=1)
    np.testing.assert_allclose(d, 0.65)
    assert wood_distance(TRUNK_CENTER[None], tree)[0] < 0
    assert plan["metrics"]["unreachable"] == 0
    radius = plan["robots"][0]["shoulder_radius_m"]
    centres = np.array([z["center"] for z in plan["zones"]])
    assert wood_distance(centres, tree).min() >= radius
    assert validate_plan(folder) == []


@pytest.fixture(scope="module")
def mesh_detour_plan(ur5: Robot, tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    # the detour tree's wood given as a triangle mesh (as loaded trees come): the
    # reach oracle and OMPL's checks answer from the compiled triangle kernel
    from dataclasses import replace

    from orchard.world.export import wood_mesh

    tree = detour_tree()
    mesh = wood_mesh(tree)
    empty = np.zeros((0, 3))
    meshed = replace(
        tree, branch_p0=empty, branch_p1=empty, branch_radius_m=np.zeros(0),
        wood_vertices=np.asarray(mesh.vertices), wood_faces=np.asarray(mesh.faces),
    )  # fmt: skip
    folder = tmp_path_factory.mktemp("mesh-detour")
    return planned(meshed, ur5, folder), folder


def test_mesh_wood_blocked_move_becomes_a_detour_that_validates(
    mesh_detour_plan: tuple[dict, Path],
) -> None:
    plan, folder = mesh_detour_plan
    detours = [
        s["move"] for r in plan["robots"] for s in r["route"] if s["move"]["status"] == "detour"
    ]
    assert detours and plan["metrics"]["unreachable"] == 0
    tree = detour_tree()  # the same wood as capsules: the mesh is inscribed in them
    for robot in plan["robots"]:
        for step in robot["route"]:
            clearance = wood_distance(densify(np.array(step["move"]["path"])), tree)
            assert clearance.min() >= robot["shoulder_radius_m"] - 0.01, step["zone"]
    assert validate_plan(folder) == []
