"""Shared inputs for the engine tests: the demo world and its serial plan (see conftest)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from orchard.engine.local import LocalEngine
from orchard.fleet import load_robot
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_json
from orchard.plan.results import Plan
from orchard.plan.store import TreeStore
from orchard.world import load_world
from orchard.world.tree import World

WORLD, ROBOT, FLEET = "demo", "ur5-lift", 1


@dataclass(frozen=True, eq=False)
class Reference:
    """The demo inputs, the serial plan, its JSON text and the store it filled."""

    world: World
    robot: Robot
    params: PlanParams
    text: str
    store_dir: Path
    plan: Plan


def build_reference(store_dir: Path) -> Reference:
    """Plan the demo world serially, filling a tree store at ``store_dir``."""
    world, robot, params = load_world(WORLD), load_robot(ROBOT), PlanParams(fleet=FLEET)
    plan = plan_world(world, robot, params, engine=LocalEngine(1), store=TreeStore(store_dir))
    return Reference(world, robot, params, plan_json(plan), store_dir, plan)
