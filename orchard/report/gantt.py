"""Gantt chart of a plan: one lane per robot, moves and zone work as bars, waits as gaps."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from orchard.report.draw_data import PlanIndex, index_plan
from orchard.report.style import (
    FONT,
    MOVE_RGBA,
    TITLE_FONT,
    count,
    format_s,
    new_figure,
    robot_colours,
    save_png,
    time_unit,
)

LANE_IN = 0.32
MOVE_SHADE = {
    "straight": (0.66, 0.66, 0.66, 1.0),
    "detour": (*MOVE_RGBA["detour"][:3], 0.85),
    "drive": (0.30, 0.30, 0.30, 1.0),
}


def _bars(index: PlanIndex, k: int, unit_s: float) -> dict[str, list[tuple[float, float]]]:
    """(start, width) bars of robot ``k`` per kind: work and each move status."""
    bars: dict[str, list[tuple[float, float]]] = {"work": [], **{s: [] for s in MOVE_SHADE}}
    for s in index.robots[k].steps:
        move_end = s.start_s + s.move_s
        kind = s.status if s.status in MOVE_SHADE else "straight"
        if s.move_s > 0:
            bars[kind].append((s.start_s / unit_s, s.move_s / unit_s))
        if s.end_s > move_end:
            bars["work"].append((move_end / unit_s, (s.end_s - move_end) / unit_s))
    return bars


PAST_RGBA = (0.78, 0.78, 0.78, 1.0)


def _past_bars(past: Mapping[str, Any], at_s: float, unit_s: float) -> dict[str, list]:
    """Per robot id: (start, width) bars of the parent's steps, cut at ``at_s``."""
    out: dict[str, list[tuple[float, float]]] = {}
    for robot in index_plan(past).robots:
        for s in robot.steps:
            a, b = s.start_s, min(s.end_s, at_s)
            if b > a:
                out.setdefault(robot.id, []).append((a / unit_s, (b - a) / unit_s))
    return out


def draw_gantt(
    plan: Mapping[str, Any],
    path: str | Path,
    *,
    index: PlanIndex | None = None,
    past: Mapping[str, Any] | None = None,
) -> Path:
    """Draw every robot's schedule over time; write a PNG to ``path``. ``past``: for a
    continuation plan, its parent plan, drawn in grey up to the continuation's start."""
    index = index if index is not None else index_plan(plan)
    at_s = float(plan["parent"]["at_s"]) if past is not None and "parent" in plan else None
    n = len(index.robots)
    colours = robot_colours(max(n, 1))
    span_s = max(index.makespan_s, max((r.finish_s for r in index.robots), default=0.0), 1.0)
    unit_name, unit_s = time_unit(span_s)
    fig = new_figure(11.0, 1.1 + LANE_IN * max(n, 5))
    h = fig.get_figheight()
    ax = fig.add_axes((0.07, 0.6 / h, 0.74, 1 - 1.05 / h))
    before = _past_bars(past, at_s, unit_s) if past is not None and at_s is not None else {}
    for k, robot in enumerate(index.robots):
        lane = n - 1 - k
        bars = _bars(index, k, unit_s)
        if before.get(robot.id):
            ax.broken_barh(
                before[robot.id],
                (lane - 0.36, 0.72),
                facecolors=[PAST_RGBA],
                edgecolor="none",
                linewidth=0,
                antialiased=False,
            )
        lane_start = at_s / unit_s if at_s is not None else 0.0
        ax.broken_barh(
            [(lane_start, max(robot.finish_s / unit_s - lane_start, 0.0))],
            (lane - 0.36, 0.72),
            facecolors="white",
            edgecolor=(0.6, 0.6, 0.6),
            linewidth=0.6,
        )
        for kind, spans in bars.items():
            if spans:
                colour = colours[k] if kind == "work" else MOVE_SHADE[kind]
                ax.broken_barh(
                    spans,
                    (lane - 0.36, 0.72),
                    facecolors=[colour],
                    edgecolor="none",
                    linewidth=0,
                    antialiased=False,
                )
        ax.text(
            robot.finish_s / unit_s,
            lane,
            f" {format_s(robot.finish_s)}",
            va="center",
            fontsize=FONT - 2,
            zorder=5,
            bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.5},
        )
    ax.axvline(index.makespan_s / unit_s, color="black", lw=1.3)
    if at_s is not None:
        ax.axvline(at_s / unit_s, color=(0.85, 0.2, 0.1), lw=1.3, ls=":")
    if index.makespan_lower_bound_s > 0:
        ax.axvline(index.makespan_lower_bound_s / unit_s, color=(0.1, 0.4, 0.9), lw=1.3, ls="--")
    ax.set_yticks(np.arange(n), [r.id for r in reversed(index.robots)], fontsize=FONT - 1)
    ax.set_ylim(-0.7, n - 0.3)
    ax.set_xlim(0.0, span_s * 1.09 / unit_s)
    ax.set_xlabel(f"time ({unit_name})", fontsize=FONT)
    ax.tick_params(axis="x", labelsize=FONT - 1)
    ax.grid(True, axis="x", color=(0.88, 0.88, 0.88), lw=0.5)
    ax.set_axisbelow(True)
    busy = sum(s.end_s - s.start_s - s.move_s for r in index.robots for s in r.steps)
    total = span_s * max(n, 1)
    ax.set_title(
        f"{index.name}: schedule of {count(n, 'robot')}, makespan "
        f"{format_s(index.makespan_s)}, arms picking {100 * busy / total:.0f} % of robot-time",
        fontsize=TITLE_FONT,
        loc="left",
    )
    handles: list[Any] = [
        Patch(facecolor=colours[0], label="zone work (robot colour)"),
        Patch(facecolor=MOVE_SHADE["straight"], label="shoulder move"),
        Patch(facecolor=MOVE_SHADE["detour"], label="OMPL detour move"),
        Patch(facecolor=MOVE_SHADE["drive"], label="drive to a tree side"),
        Patch(facecolor="white", edgecolor=(0.6, 0.6, 0.6), label="gap: waiting"),
        Line2D([], [], color="black", lw=1.3, label=f"makespan {format_s(index.makespan_s)}"),
    ]
    if at_s is not None:
        handles += [
            Patch(facecolor=PAST_RGBA, label="parent plan before the replan"),
            Line2D(
                [], [], color=(0.85, 0.2, 0.1), lw=1.3, ls=":", label=f"replan at {format_s(at_s)}"
            ),
        ]
    if index.makespan_lower_bound_s > 0:
        handles.append(
            Line2D(
                [],
                [],
                color=(0.1, 0.4, 0.9),
                lw=1.3,
                ls="--",
                label=f"lower bound {format_s(index.makespan_lower_bound_s)}",
            )
        )
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=FONT - 1,
        frameon=False,
    )
    return save_png(fig, path)
