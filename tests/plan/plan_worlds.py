"""Tiny hand-built worlds that plan in about a second, for the pipeline tests.

Run as a script (``python plan_worlds.py SEED``) it prints the plan.json text of
the 2 x 2 stick-tree block planned with that seed by two robots, so that tests
can plan in fresh processes and compare bytes.
"""

from __future__ import annotations

import sys

import numpy as np

from orchard.world import Row, Tree, World

ROW_SPACING_M = 3.5
STICK_TRUNK_M = 2.8
APPLE_RADIUS_M = np.array([0.04])  # one radius for every apple of a tree


def stick_tree(
    tree_id: str, base: np.ndarray, rng: np.random.Generator, apples: int, row: int = -1
) -> Tree:
    """A trunk and two side branches, apples hung in a 0.8 m box around the trunk."""
    p0 = base + np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.8]])
    p1 = base + np.array([[0.0, 0.0, STICK_TRUNK_M], [0.4, 0.3, 1.5], [-0.4, -0.3, 2.2]])
    fruit = base + rng.uniform([-0.4, -0.4, 0.6], [0.4, 0.4, 2.6], size=(apples, 3))
    return Tree(tree_id, base, fruit, APPLE_RADIUS_M, p0, p1, np.array([0.05, 0.02, 0.02]), row=row)


def stick_block(
    rows: int = 2,
    per_row: int = 2,
    *,
    tree_spacing_m: float = 3.0,
    apples: int = 12,
    seed: int = 0,
) -> World:
    """Rows ``ROW_SPACING_M`` apart along x; tree ``t{row * per_row + j}`` at x = j * spacing."""
    rng = np.random.default_rng(seed)
    trees, row_list = [], []
    for r in range(rows):
        ids = []
        for j in range(per_row):
            tid = f"t{r * per_row + j}"
            base = np.array([j * tree_spacing_m, r * ROW_SPACING_M, 0.0])
            trees.append(stick_tree(tid, base, rng, apples, row=r))
            ids.append(tid)
        row_list.append(Row(r, r * ROW_SPACING_M, 0.0, (per_row - 1) * tree_spacing_m, tuple(ids)))
    return World("sticks", tuple(trees), tuple(row_list), ROW_SPACING_M, tree_spacing_m, 5.0)


def octahedron(center: tuple[float, float, float], radius_m: float) -> np.ndarray:
    """Six points ``radius_m`` from ``center`` along the axes."""
    axes = np.vstack([np.eye(3), -np.eye(3)])
    return np.asarray(center, dtype=np.float64) + radius_m * axes


def detour_tree() -> Tree:
    """Two apple clusters west and east of a trunk, a branch across the line between them.

    The zones' shoulder positions lie on either side of the trunk at its height,
    so the straight move between them is blocked by the trunk and the cross branch.
    """
    apples = np.vstack([octahedron((-0.9, 0.0, 1.5), 0.25), octahedron((0.9, 0.0, 1.5), 0.25)])
    p0 = np.array([[0.0, 0.0, 0.0], [0.0, -0.6, 1.5]])
    p1 = np.array([[0.0, 0.0, 2.6], [0.0, 0.6, 1.5]])
    return Tree("t0", np.zeros(3), apples, APPLE_RADIUS_M, p0, p1, np.array([0.08, 0.04]))


TRUNK_CENTER = np.array([0.0, 0.0, 1.5])


def trunk_tree(trunk_radius_m: float = 0.08, sphere_m: float = 0.65) -> Tree:
    """Apples on a band of a sphere (radius ``sphere_m``) around ``TRUNK_CENTER``; a trunk
    runs up through that centre, so the apples' enclosing-ball centre is in wood."""
    pts = []
    for i, elevation in enumerate((-25.0, 25.0)):
        for k in range(8):
            az = 2.0 * np.pi * (k + 0.5 * i) / 8
            el = np.radians(elevation)
            unit = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
            pts.append(TRUNK_CENTER + sphere_m * unit)
    p0, p1 = np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 2.6]])
    return Tree(
        "t0", np.zeros(3), np.array(pts), APPLE_RADIUS_M, p0, p1, np.array([trunk_radius_m])
    )


def block_plan_json(seed: int) -> str:
    """plan.json text of the 2 x 2 block planned by two UR5 robots with ``seed``."""
    from orchard.fleet import load_robot
    from orchard.params import PlanParams
    from orchard.plan.pipeline import plan_world
    from orchard.plan.planfile import plan_json

    plan = plan_world(stick_block(), load_robot("ur5-lift"), PlanParams(seed=seed, fleet=2))
    return plan_json(plan)


if __name__ == "__main__":
    sys.stdout.write(block_plan_json(int(sys.argv[1])))
