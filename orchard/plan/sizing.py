"""Fleet sizing: plan the trees once, run the fleet stage for every fleet size.

The tree plans do not depend on the fleet, so a sweep over 1..16 robots costs one
tree stage plus one fleet stage (about a second) per size. The smallest fleet
whose makespan meets the deadline is chosen; without a deadline, or when no
fleet meets it, the fleet with the smallest makespan (the smallest such fleet).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from orchard.durations import parse_duration_s as parse_any_duration_s
from orchard.engine.local import Engine, Progress
from orchard.errors import InputError
from orchard.fleet.layout import AisleLayout, fleet_capacity
from orchard.fleet.robot import Robot
from orchard.params import PlanParams
from orchard.plan.fleet_stage import fleet_result
from orchard.plan.metrics import plan_metrics
from orchard.plan.pipeline import plan_trees
from orchard.plan.results import Plan
from orchard.plan.store import TreeStore
from orchard.plan.tasks import zone_diameter_m
from orchard.plan.world_frame import in_world_frame
from orchard.world.tree import World

MAX_FLEET = 1000
MAX_DEADLINE_S = 366 * 86400.0


def parse_fleets(text: str) -> tuple[int, ...]:
    """``"1-16"``, ``"4"`` or ``"1,2,4,8"`` as sorted distinct fleet sizes."""
    out: set[int] = set()
    for part in str(text).split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not m:
            raise InputError(f"--fleet must look like 1-16 or 1,2,4, got {text!r}")
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if not 1 <= lo <= hi <= MAX_FLEET:
            raise InputError(f"--fleet sizes must be in 1..{MAX_FLEET}, low to high, got {text!r}")
        out.update(range(lo, hi + 1))
    return tuple(sorted(out))


def parse_duration_s(text: str) -> float:
    """``--deadline``: ``"8h"``, ``"90m"``, ``"2d"``, ``"3600s"`` or ``"3600"`` (seconds) in
    seconds, longer than 0 and at most a year (:func:`orchard.durations.parse_duration_s`)."""
    return parse_any_duration_s(text, "--deadline", max_s=MAX_DEADLINE_S, positive=True)


@dataclass(frozen=True)
class SizeRow:
    """One fleet size: makespan, the certified bound and the bound without safety rules."""

    fleet: int
    makespan_s: float
    bound_s: float
    old_bound_s: float

    @property
    def efficiency(self) -> float:
        return self.bound_s / self.makespan_s if self.makespan_s > 0 else 1.0

    @property
    def old_efficiency(self) -> float:
        return self.old_bound_s / self.makespan_s if self.makespan_s > 0 else 1.0


@dataclass(frozen=True, eq=False)
class Sizing:
    """The sweep, the deadline (s, or None) and the chosen fleet's plan."""

    rows: tuple[SizeRow, ...]
    deadline_s: float | None
    chosen: int
    meets_deadline: bool
    plan: Plan


def choose_fleet(rows: Sequence[SizeRow], deadline_s: float | None) -> tuple[int, bool]:
    """The smallest fleet meeting the deadline, else the fastest (smallest of equals)."""
    if deadline_s is not None:
        for row in sorted(rows, key=lambda r: r.fleet):
            if row.makespan_s <= deadline_s:
                return row.fleet, True
    fastest = min(rows, key=lambda r: (r.makespan_s, r.fleet))
    return fastest.fleet, False


def size_fleet(
    world: World,
    robot: Robot,
    params: PlanParams,
    fleets: Sequence[int],
    deadline_s: float | None = None,
    *,
    engine: Engine | None = None,
    progress: Progress | None = None,
    store: TreeStore | None = None,
) -> Sizing:
    """Plan the trees once, the fleet stage for each size in ``fleets``; see the module."""
    if not fleets:
        raise InputError("--fleet needs at least one fleet size")
    trees = plan_trees(world, robot, params, engine=engine, progress=progress, store=store)
    beta_m = zone_diameter_m(params, robot)
    rows, plans = [], {}
    for m in fleets:
        p = replace(params, fleet=m)
        result = fleet_result(world, robot, p, trees)
        metrics = plan_metrics(trees, result.routes, result.bound.value_s)
        rows.append(SizeRow(m, metrics.makespan_s, result.bound.value_s, result.bound.old_s))
        plans[m] = Plan(world, robot, p, beta_m, tuple(trees), result.routes, metrics)
    chosen, meets = choose_fleet(rows, deadline_s)
    return Sizing(tuple(rows), deadline_s, chosen, meets, in_world_frame(plans[chosen]))


def _hours(seconds: float) -> str:
    return f"{seconds / 3600.0:.2f} h"


def sizing_markdown(sizing: Sizing, world: str, robot: str, picture: str | None) -> str:
    """``fleet_size.md``: the sweep as a table, the chosen fleet marked."""
    lines = [f"# Fleet size: {world}, robot {robot}", ""]
    if sizing.deadline_s is None:
        lines.append(f"No deadline: the fastest fleet is **{sizing.chosen}** robots.")
    elif sizing.meets_deadline:
        lines.append(
            f"Deadline {_hours(sizing.deadline_s)}: the smallest fleet that meets it is "
            f"**{sizing.chosen}** robots (its plan is in this folder)."
        )
    else:
        lines.append(
            f"Deadline {_hours(sizing.deadline_s)}: **no fleet size tried meets it**; "
            f"the fastest, {sizing.chosen} robots, is planned in this folder."
        )
    lines += [
        "",
        "Efficiency = certified lower bound / makespan (bound with the safety rules, "
        "docs/fleet.md); the bound without them is shown too.",
        "",
        "| robots | makespan | lower bound | efficiency | bound without safety | its efficiency "
        "| meets deadline |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in sizing.rows:
        mark = " (chosen)" if row.fleet == sizing.chosen else ""
        meets = (
            ""
            if sizing.deadline_s is None
            else ("yes" if row.makespan_s <= sizing.deadline_s else "no")
        )
        lines.append(
            f"| {row.fleet}{mark} | {row.makespan_s:.0f} s ({_hours(row.makespan_s)}) "
            f"| {row.bound_s:.0f} s | {row.efficiency:.3f} | {row.old_bound_s:.0f} s "
            f"| {row.old_efficiency:.3f} | {meets} |"
        )
    if picture:
        lines += ["", f"![makespan and efficiency against robots]({picture})"]
    return "\n".join(lines) + "\n"


def draw_sizing(sizing: Sizing, path: Path) -> Path:
    """A plot of makespan (h) and efficiency against the number of robots."""
    from orchard.report.style import new_figure, save_png

    fig = new_figure(6.4, 3.6)
    ax = fig.add_subplot(1, 1, 1)
    fleets = [r.fleet for r in sizing.rows]
    ax.plot(fleets, [r.makespan_s / 3600.0 for r in sizing.rows], "o-", color="tab:blue")
    ax.set_xlabel("robots")
    ax.set_ylabel("makespan (h)", color="tab:blue")
    if sizing.deadline_s is not None:
        ax.axhline(sizing.deadline_s / 3600.0, color="tab:red", ls="--", lw=1, label="deadline")
        ax.legend(loc="upper right", fontsize=8)
    chosen = next(r for r in sizing.rows if r.fleet == sizing.chosen)
    ax.plot([chosen.fleet], [chosen.makespan_s / 3600.0], "*", ms=14, color="tab:red")
    eff = ax.twinx()
    eff.plot(fleets, [r.efficiency for r in sizing.rows], "s-", color="tab:green", ms=4)
    eff.set_ylabel("efficiency (bound / makespan)", color="tab:green")
    eff.set_ylim(0.0, 1.05)
    fig.tight_layout()
    return save_png(fig, path)


SIZE_FILE = "fleet_size.md"
SIZE_PICTURE = "fleet_size.png"


@dataclass(frozen=True, eq=False)
class SizeResult:
    sizing: Sizing
    out_dir: Path
    text: str


DEFAULT_MAX_FLEET = 16


def default_fleets(world: World, robot: Robot) -> list[int]:
    """1 .. 16 robots, or as many as the world's aisles hold at the robots' safety
    distance when that is fewer (a small block)."""
    top = DEFAULT_MAX_FLEET
    if world.rows:
        top = min(top, fleet_capacity(AisleLayout.from_world(world), robot.safety_distance_m))
    return list(range(1, max(top, 1) + 1))


def run_size(
    world_name: str,
    robot_name: str,
    fleets_text: str | None,
    deadline_text: str | None,
    out_dir: str | None,
    *,
    workers: int | None = None,
    quiet: bool = False,
) -> SizeResult:
    """``orchard size``: check every input and the output folder, sweep, write DIR
    (the chosen fleet's plan folder plus ``fleet_size.md`` and ``fleet_size.png``)."""
    from orchard.engine.local import LocalEngine
    from orchard.fleet import load_robot
    from orchard.output import write_plan
    from orchard.output.folder import check_out_dir
    from orchard.report.progress import ProgressPrinter
    from orchard.run import check_fleet
    from orchard.world import load_world

    world = load_world(world_name)
    robot = load_robot(robot_name)
    fleets = parse_fleets(fleets_text) if fleets_text is not None else default_fleets(world, robot)
    deadline = parse_duration_s(deadline_text) if deadline_text is not None else None
    check_fleet(world, max(fleets), robot)
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InputError(f"--workers must be a positive integer, got {workers!r}")
    out = check_out_dir(Path(out_dir) if out_dir else Path("out") / f"{world.name}-size")
    sizing = size_fleet(
        world,
        robot,
        PlanParams(),
        fleets,
        deadline,
        engine=LocalEngine(workers),
        progress=ProgressPrinter("trees planned", quiet=quiet),
    )
    text = sizing_markdown(sizing, world.name, robot.name, SIZE_PICTURE)
    write_plan(
        sizing.plan,
        out,
        extra={
            SIZE_FILE: lambda p: p.write_text(text, encoding="utf-8"),
            SIZE_PICTURE: lambda p: draw_sizing(sizing, p),
        },
    )
    return SizeResult(sizing, out, text)
