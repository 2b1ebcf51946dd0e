"""Plain-text summaries of a plan, for the terminal and for summary.md."""

from __future__ import annotations

from collections.abc import Sequence

from orchard.plan.results import Plan
from orchard.report.warnings import plan_warnings
from orchard.world.tree import World


def _fmt_s(seconds: float) -> str:
    h, rest = divmod(seconds, 3600.0)
    m, s = divmod(rest, 60.0)
    return f"{int(h)}:{int(m):02d}:{s:04.1f}" if h else f"{int(m)}:{s:04.1f}"


_GROUND_FROM = {"wood": "the wood's feet (trunks' bases, posts)", "file": "the ground points given"}


def _ground_rows(world: World) -> list[tuple[str, str]]:
    """A ``ground`` row for a ground that is not flat at z = 0 (none otherwise)."""
    g = world.ground
    if g.is_flat:
        return []
    z = g.points_xyz[:, 2]
    return [
        (
            "ground",
            f"sloped, through {len(z)} points from {_GROUND_FROM.get(g.source, g.source)}, "
            f"z {float(z.min()):.2f} to {float(z.max()):.2f} m; lift and carry heights are "
            "above it",
        )
    ]


def summary_rows(plan: Plan) -> list[tuple[str, str]]:
    """(label, value) pairs: the plan's headline figures."""
    m = plan.metrics
    world = plan.world
    return [
        ("world", f"{world.name} ({len(world.trees)} trees, {world.n_apples} apples)"),
        *(
            [
                (
                    "rows",
                    f"{len(world.rows)}, {world.frame.heading_deg:.1f} degrees from the x "
                    "axis (planned in their frame; the plan keeps your coordinates)",
                )
            ]
            if world.frame is not None
            else []
        ),
        *_ground_rows(world),
        ("robot", f"{plan.robot.name} x {len(plan.routes)}"),
        (
            "setup per zone",
            f"{plan.robot.setup_s:g} s"
            if plan.robot.setup_s is not None
            else "0 s (the robot file gives no setup_s; counted as 0)",
        ),
        ("beta (zone diameter)", f"{plan.beta_m:.3f} m"),
        ("zoning", plan.params.zoning),
        ("zones", f"{m.zones} (certified lower bound {m.zones_lower_bound}, obstacle-free)"),
        *(
            [
                (
                    "zones: candidate LP bound",
                    f"{m.zones_candidate_bound} (each tree's LP value rounded up; "
                    f"{m.zones_candidate_lp_bound:.1f} unrounded; over the reach-aware "
                    "cover's candidate positions only, not a certificate over all of space)",
                )
            ]
            if m.zones_candidate_lp_bound > 0
            else []
        ),
        ("apples picked", f"{world.n_apples - m.unreachable}"),
        ("unreachable apples", f"{m.unreachable}"),
        ("shoulder moves", f"{m.shoulder_moves} ({m.shoulder_m:.2f} m)"),
        ("arm path", f"{m.arm_m:.2f} m"),
        ("drive path", f"{m.drive_m:.2f} m"),
        ("moves checked", f"{m.straight_checks} straight, {m.blocked_moves} blocked"),
        ("OMPL detours", f"{m.ompl_calls} calls, {m.infeasible_moves} infeasible"),
        *(
            [("zone centres moved", f"{m.centers_moved} (zones split {m.zones_split})")]
            if plan.params.zoning == "hopp"
            else []
        ),
        ("makespan", f"{m.makespan_s:.1f} s ({_fmt_s(m.makespan_s)})"),
        ("makespan lower bound", f"{m.makespan_lower_bound_s:.1f} s"),
        ("efficiency", f"{100.0 * m.efficiency:.1f} %"),
        *[("warning", w) for w in plan_warnings(plan)],
    ]


def robot_rows(plan: Plan) -> list[tuple[str, str, str, str]]:
    """(robot, zones, apples, finish) per robot."""
    return [
        (
            r.id,
            str(len(r.steps)),
            str(sum(len(s.picks) for s in r.steps)),
            f"{r.finish_s:.1f} s",
        )
        for r in plan.routes
    ]


def table(rows: Sequence[tuple[str, ...]], header: tuple[str, ...] | None = None) -> str:
    """A fixed-width text table."""
    all_rows = ([header] if header else []) + list(rows)
    widths = [max(len(r[i]) for r in all_rows) for i in range(len(all_rows[0]))]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in all_rows
    ]
    if header:
        lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def summary_text(plan: Plan) -> str:
    text = table(summary_rows(plan))
    if len(plan.routes) > 1:
        text += "\n\n" + table(robot_rows(plan), ("robot", "zones", "apples", "finish"))
    return text


def summary_markdown(plan: Plan, pictures: Sequence[str] = ()) -> str:
    """``summary.md``: the headline figures, per-robot finish times, unreachable apples,
    and the pictures (file names in the same folder)."""
    m = plan.metrics
    lines = [f"# Harvest plan: {plan.world.name}", "", "| | |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in summary_rows(plan)]
    lines += ["", "## Robots", "", "| robot | zones | apples | finish |", "|---|---|---|---|"]
    lines += [f"| {' | '.join(r)} |" for r in robot_rows(plan)]
    lines += ["", "## Unreachable apples", ""]
    reasons: dict[str, int] = {}
    for tree in plan.trees:
        for _, reason in tree.unreachable:
            reasons[reason] = reasons.get(reason, 0) + 1
    if reasons:
        lines += ["| reason | apples |", "|---|---|"]
        lines += [f"| {r} | {n} |" for r, n in sorted(reasons.items())]
    else:
        lines.append(f"None: all {plan.world.n_apples} apples are picked.")
    images = [p for p in pictures if p.endswith(".png")]
    scenes = [p for p in pictures if not p.endswith(".png")]
    if images or scenes:
        lines += ["", "## Pictures", ""]
        lines += [f"![{p[:-4].replace('_', ' ')}]({p})" for p in images]
        lines += [f"3D scene for any glTF viewer: [{p}]({p})" for p in scenes]
    lines += [
        "",
        f"Makespan {m.makespan_s:.1f} s, lower bound {m.makespan_lower_bound_s:.1f} s, "
        f"efficiency {100 * m.efficiency:.1f} %.",
        "",
    ]
    return "\n".join(lines)
