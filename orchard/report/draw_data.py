"""The parts of a plan dict (plan.json) the pictures draw, as arrays.

Reads only the plan's fields (never the planner's objects), so pictures can be
made for any plan folder. The plan's structure is checked first by the one reader
of plan files (:mod:`orchard.plan_reader`); a missing field or a bad value raises
:class:`InputError` naming it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from orchard.errors import InputError
from orchard.plan_reader import require_structure
from orchard.world.frame import RowFrame


@dataclass(frozen=True, eq=False)
class StepView:
    """One route step: the move there and the work at the zone."""

    zone: int  # index into PlanIndex.zone_ids (-1: zone not listed)
    unit: str  # "t12:south"
    path: np.ndarray  # (p, 3)
    status: str
    start_s: float
    move_s: float
    end_s: float


@dataclass(frozen=True, eq=False)
class RobotView:
    id: str
    depot: np.ndarray  # (3,)
    steps: tuple[StepView, ...]
    finish_s: float


def _row_frame(frame: Any) -> RowFrame | None:
    if frame is None:
        return None
    return RowFrame(float(frame["heading_deg"]), np.asarray(frame["origin_xy"][:2], dtype=float))


@dataclass(frozen=True, eq=False)
class PlanIndex:
    """Trees, apples, zones and routes of a plan as numpy arrays with integer links."""

    name: str
    tree_ids: tuple[str, ...]
    tree_base: np.ndarray  # (t, 3)
    rows: tuple[tuple[int, float, float, float], ...]  # (index, y_m, x_start_m, x_end_m)
    row_frame: RowFrame | None  # the frame ``rows`` are in (None: the plan's own axes)
    row_spacing_m: float
    tree_spacing_m: float
    apple_ids: tuple[str, ...]
    apple_xyz: np.ndarray  # (n, 3)
    apple_tree: np.ndarray  # (n,) tree index
    apple_zone: np.ndarray  # (n,) zone index, -1 when in no zone
    zone_ids: tuple[str, ...]
    zone_center: np.ndarray  # (z, 3)
    zone_tree: np.ndarray  # (z,) tree index
    zone_rank: np.ndarray  # (z,) position of the zone among its tree's zones
    zone_robot: np.ndarray  # (z,) index of the robot that works it, -1 if none
    robots: tuple[RobotView, ...]
    makespan_s: float
    makespan_lower_bound_s: float

    def from_row_frame(self, xy: np.ndarray) -> np.ndarray:
        """Points ``(n, 2)`` given in the rows' frame, in the plan's coordinates."""
        return xy if self.row_frame is None else self.row_frame.to_world(xy)

    def to_row_frame(self, xy: np.ndarray) -> np.ndarray:
        """Points ``(n, 2)`` of the plan in the rows' frame."""
        return xy if self.row_frame is None else self.row_frame.to_frame(xy)

    def tree_index(self, tree_id: str) -> int:
        """Index of ``tree_id``; InputError naming it and a few valid ids otherwise."""
        try:
            return self.tree_ids.index(tree_id)
        except ValueError:
            few = ", ".join(self.tree_ids[:8]) + (", ..." if len(self.tree_ids) > 8 else "")
            raise InputError(
                f"no tree {tree_id!r} in plan {self.name!r} ({len(self.tree_ids)} trees: {few})"
            ) from None


def _get(d: Mapping[str, Any], key: str, where: str) -> Any:
    try:
        return d[key]
    except (KeyError, TypeError):
        raise InputError(f"plan has no field {where}{key!r}") from None


def _points(values: list[Any], what: str) -> np.ndarray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.size == 0:
        return np.zeros((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"plan field {what} must hold [x, y, z] points, got shape {arr.shape}")
    return arr


def _trees(plan: Mapping[str, Any], apples: list[Any]) -> tuple[list[str], np.ndarray]:
    world = _get(plan, "world", "")
    listed = world.get("tree_list") if isinstance(world, Mapping) else None
    if listed:
        return [str(t["id"]) for t in listed], _points([t["base"] for t in listed], "tree_list")
    # Older plans: trees from the apples, bases under the apples' mean.
    ids = sorted({str(a["tree"]) for a in apples}, key=lambda s: (len(s), s))
    base = []
    for tid in ids:
        pts = np.array([a["xyz"] for a in apples if a["tree"] == tid], dtype=np.float64)
        base.append([pts[:, 0].mean(), pts[:, 1].mean(), 0.0])
    return ids, _points(base, "apples")


def _robots(plan: Mapping[str, Any], zone_of: dict[str, int]) -> tuple[RobotView, ...]:
    robots = []
    for r in _get(plan, "robots", ""):
        steps = []
        for s in _get(r, "route", "robots[]."):
            move = _get(s, "move", "route[].")
            steps.append(
                StepView(
                    zone=zone_of.get(str(_get(s, "zone", "route[].")), -1),
                    unit=str(s.get("unit", "")),
                    path=_points(_get(move, "path", "move."), "move.path"),
                    status=str(move.get("status", "straight")),
                    start_s=float(_get(s, "start_s", "route[].")),
                    move_s=float(move.get("time_s", 0.0)),
                    end_s=float(_get(s, "end_s", "route[].")),
                )
            )
        finish = float(r.get("finish_s", steps[-1].end_s if steps else 0.0))
        depot = np.asarray(_get(r, "depot", "robots[]."), dtype=np.float64).reshape(3)
        robots.append(RobotView(str(_get(r, "id", "robots[].")), depot, tuple(steps), finish))
    return tuple(robots)


def index_plan(plan: Mapping[str, Any], *, check: bool = True) -> PlanIndex:
    """Build the :class:`PlanIndex` of a plan dict (InputError on a structural problem).
    ``check=False`` skips the structure check, for a plan orchard has just written
    itself (``orchard plan``'s own pictures); any plan read from elsewhere is checked."""
    if check:
        require_structure(plan, full=False)
    apples = _get(plan, "apples", "")
    zones = _get(plan, "zones", "")
    world = _get(plan, "world", "")
    tree_ids, tree_base = _trees(plan, apples)
    tree_of = {t: i for i, t in enumerate(tree_ids)}
    apple_ids = tuple(str(a["id"]) for a in apples)
    apple_of = {a: i for i, a in enumerate(apple_ids)}
    apple_tree = np.array([tree_of.get(str(a["tree"]), -1) for a in apples], dtype=np.int64)
    zone_ids = tuple(str(z["id"]) for z in zones)
    zone_of = {z: i for i, z in enumerate(zone_ids)}
    zone_tree = np.array([tree_of.get(str(z["tree"]), -1) for z in zones], dtype=np.int64)
    zone_rank = np.zeros(len(zones), dtype=np.int64)
    seen: dict[int, int] = {}
    for i, t in enumerate(zone_tree.tolist()):
        zone_rank[i] = seen.get(t, 0)
        seen[t] = zone_rank[i] + 1
    apple_zone = np.full(len(apple_ids), -1, dtype=np.int64)
    for i, z in enumerate(zones):
        idx = [apple_of[a] for a in z["apples"] if a in apple_of]
        apple_zone[idx] = i
    robots = _robots(plan, zone_of)
    zone_robot = np.full(len(zone_ids), -1, dtype=np.int64)
    for k, robot in enumerate(robots):
        for step in robot.steps:
            if step.zone >= 0:
                zone_robot[step.zone] = k
    metrics = plan.get("metrics", {})
    finish = max((r.finish_s for r in robots), default=0.0)
    rows = tuple(
        (int(r["index"]), float(r["y_m"]), float(r["x_start_m"]), float(r["x_end_m"]))
        for r in world.get("rows", [])
    )
    return PlanIndex(
        name=str(world.get("name", "plan")),
        tree_ids=tuple(tree_ids),
        tree_base=tree_base,
        rows=rows,
        row_frame=_row_frame(world.get("row_frame")),
        row_spacing_m=float(world.get("row_spacing_m", 0.0)),
        tree_spacing_m=float(world.get("tree_spacing_m", 0.0)),
        apple_ids=apple_ids,
        apple_xyz=_points([a["xyz"] for a in apples], "apples[].xyz"),
        apple_tree=apple_tree,
        apple_zone=apple_zone,
        zone_ids=zone_ids,
        zone_center=_points([z["center"] for z in zones], "zones[].center"),
        zone_tree=zone_tree,
        zone_rank=zone_rank,
        zone_robot=zone_robot,
        robots=robots,
        makespan_s=float(metrics.get("makespan_s", finish)),
        makespan_lower_bound_s=float(metrics.get("makespan_lower_bound_s", 0.0)),
    )


def default_tree(index: PlanIndex) -> str:
    """The tree with the most zones (the first such tree), or the first tree."""
    if not index.tree_ids:
        raise InputError(f"plan {index.name!r} has no trees to draw")
    counts = np.bincount(index.zone_tree[index.zone_tree >= 0], minlength=len(index.tree_ids))
    return index.tree_ids[int(np.argmax(counts))] if counts.size else index.tree_ids[0]
