"""Per-tree tasks: a tree plus the wood around it, as plain arrays for any worker."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from orchard.errors import InputError
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.results import TreePlan
from orchard.plan.tree_stage import Wood, plan_tree
from orchard.reach.approach import arm_sweep
from orchard.reach.sides import Layout
from orchard.world.frame import row_frame_world
from orchard.world.tree import Tree, World


@dataclass(frozen=True, eq=False)
class TreeTask:
    """Everything one worker needs to plan one tree; pickles cheaply (arrays only)."""

    tree: Tree
    wood: Wood
    layout: Layout
    robot: Robot
    params: PlanParams
    beta_m: float  # zone diameter, resolved once (zone_diameter_m)


def zone_diameter_m(params: PlanParams, robot: Robot) -> float:
    """The zone diameter of a plan: ``params.beta_m``, or the robot's ``2 * reach_m``.

    A zone wider than the arm reaches would pick apples the arm cannot reach, so a
    ``beta_m`` above ``2 * reach_m`` is refused."""
    if params.beta_m is None:
        return robot.beta_m
    beta = float(params.beta_m)
    if beta > robot.beta_m * (1.0 + 1e-12):
        raise InputError(
            f"beta_m {beta:g} m is wider than the arm of {robot.name!r} reaches: at most "
            f"2 x reach_m = {robot.beta_m:g} m"
        )
    return beta


MAX_UNCHECKED_M = 0.25  # of an approach, before the apple: what a plan's validator allows


def check_approach(params: PlanParams, robot: Robot) -> None:
    """Refuse a stem allowance that, with the arm's radius and clearance, leaves more
    than ``MAX_UNCHECKED_M`` of every approach unchecked: the plan's validator would
    refuse every such plan (``stem_allowance_m`` is recorded with the arm's radius)."""
    stop = arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, params.stem_allowance_m)[1]
    if stop > MAX_UNCHECKED_M + 1e-12:
        raise InputError(
            f"stem_allowance_m {params.stem_allowance_m:g} m with the arm of robot "
            f"{robot.name!r} (radius {robot.arm_radius_m:g} m, clearance "
            f"{robot.arm_clearance_m:g} m) leaves the last {stop:g} m of every approach "
            f"unchecked; at most {MAX_UNCHECKED_M:g} m"
        )


def check_base_fits(world: World, robot: Robot) -> None:
    """Refuse a base at least as wide as the narrowest gap between the world's rows: it
    could not drive between them (the aisles' lines lie half-way between rows)."""
    ys = sorted(r.y_m for r in world.rows)
    gaps = [b - a for a, b in zip(ys, ys[1:], strict=False)] or [world.row_spacing_m]
    narrowest = min(gaps)
    if world.rows and robot.base_width_m >= narrowest:
        raise InputError(
            f"the base of robot {robot.name!r} is {robot.base_width_m:g} m wide, as wide as "
            f"the {narrowest:g} m between rows of world {world.name!r} or wider: it cannot "
            "drive between them"
        )


def run_task(task: TreeTask) -> TreePlan:
    return plan_tree(task.tree, task.wood, task.layout, task.robot, task.params, task.beta_m)


def layout_of(world: World) -> Layout:
    return Layout(
        row_spacing_m=world.row_spacing_m if world.rows else 0.0,
        tree_spacing_m=world.tree_spacing_m,
        ground=world.ground,
        row_lines_m=tuple(float(r.y_m) for r in sorted(world.rows, key=lambda r: r.index)),
    )


def tree_tasks(world: World, robot: Robot, params: PlanParams) -> list[TreeTask]:
    """One task per tree with apples; its wood includes every tree whose box reaches
    into the space this tree's shoulder may use. A world whose rows do not run along x
    gives tasks in its rows' frame (:func:`orchard.world.frame.row_frame_world`)."""
    world = row_frame_world(world)
    layout = layout_of(world)
    beta_m = zone_diameter_m(params, robot)
    check_approach(params, robot)
    check_base_fits(world, robot)
    # The tree stage does not use the setup time (the fleet stage charges it per
    # zone), so a stored tree stays valid when only setup_s changes.
    robot = replace(robot, setup_s=None)
    boxes = np.array([t.bounds() for t in world.trees]).reshape(-1, 2, 3)
    lines = layout.row_lines_m
    widest = max(np.diff(lines).max() if len(lines) > 1 else 0.0, layout.row_spacing_m)
    reach = np.array([max(layout.tree_spacing_m, 0.0), widest / 2.0, 0.0])
    tasks = []
    for i, tree in enumerate(world.trees):
        if tree.n_apples == 0:
            continue
        margin = reach + params.move_margin_m + robot.swept_radius_m
        lo, hi = boxes[i, 0] - margin, boxes[i, 1] + margin
        near = np.all((boxes[:, 0] <= hi) & (boxes[:, 1] >= lo), axis=1)
        near[i] = False
        neighbours = [world.trees[j] for j in np.flatnonzero(near)]
        tasks.append(TreeTask(tree, Wood.of([tree, *neighbours]), layout, robot, params, beta_m))
    return tasks
