"""Top view of a plan: rows, trees, zone centres, each robot's route and depot."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from orchard.report.draw_data import PlanIndex, index_plan
from orchard.report.style import (
    FONT,
    ROW_RGBA,
    TITLE_FONT,
    TREE_RGBA,
    count,
    format_s,
    metres_axis,
    new_figure,
    robot_colours,
    save_png,
)

CANOPY_DEPTH_M = 0.9  # drawn width of a row's fruiting wall
AXES_W_IN = 8.0
LEGEND_W_IN = 2.6
MARGIN_M = 1.0
ALL_LABELS_MAX = 30  # label every tree up to this many trees, else the row ends only


def _route_xy(index: PlanIndex, k: int) -> np.ndarray:
    robot = index.robots[k]
    parts = [robot.depot[None, :2]] + [s.path[:, :2] for s in robot.steps if len(s.path)]
    return np.vstack(parts)


def _extent(index: PlanIndex, routes: list[np.ndarray]) -> tuple[float, float, float, float]:
    pts = [index.tree_base[:, :2], index.apple_xyz[:, :2], *routes]
    pts += [index.from_row_frame(np.array([[x0, y], [x1, y]])) for _, y, x0, x1 in index.rows]
    xy = np.vstack([p for p in pts if len(p)] or [np.zeros((1, 2))])
    lo, hi = xy.min(axis=0) - MARGIN_M, xy.max(axis=0) + MARGIN_M
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


def _labelled_trees(index: PlanIndex) -> list[int]:
    n = len(index.tree_ids)
    if n <= ALL_LABELS_MAX:
        return list(range(n))
    keep: set[int] = set()
    along = index.to_row_frame(index.tree_base[:, :2])
    rows_y = np.round(along[:, 1], 3)
    for y in np.unique(rows_y):
        members = np.flatnonzero(rows_y == y)
        xs = along[members, 0]
        keep.update((int(members[np.argmin(xs)]), int(members[np.argmax(xs)])))
    return sorted(keep)


def _draw_orchard(ax: Any, index: PlanIndex, big: bool) -> None:
    half = 0.5 * (index.tree_spacing_m or 1.0)
    depth = CANOPY_DEPTH_M / 2
    for _, y, x0, x1 in index.rows:
        band = np.array(
            [[x0 - half, y - depth], [x1 + half, y - depth], [x1 + half, y + depth],
             [x0 - half, y + depth]]
        )  # fmt: skip
        ax.add_patch(
            Polygon(index.from_row_frame(band), facecolor=ROW_RGBA, edgecolor="none", zorder=1)
        )
    if len(index.apple_xyz) and not big:
        ax.scatter(*index.apple_xyz[:, :2].T, s=1.0, color=(0.8, 0.2, 0.2, 0.4), lw=0, zorder=2)
    ax.scatter(*index.tree_base[:, :2].T, s=10 if big else 30, color=TREE_RGBA, zorder=4)
    for i in _labelled_trees(index):
        x, y = index.tree_base[i, :2]
        ax.annotate(
            index.tree_ids[i],
            (x, y),
            xytext=(0, -9),
            textcoords="offset points",
            ha="center",
            va="top",
            fontsize=FONT - 2,
            color=TREE_RGBA,
            zorder=6,
        )


def _draw_depots(ax: Any, index: PlanIndex, colours: list[Any]) -> None:
    """Depot squares; robots sharing a depot get one label listing them all."""
    at: dict[tuple[float, float], list[int]] = {}
    for k, robot in enumerate(index.robots):
        at.setdefault((round(robot.depot[0], 3), round(robot.depot[1], 3)), []).append(k)
    for (x, y), ks in at.items():
        for j, k in enumerate(ks):
            ax.scatter(
                [x],
                [y],
                s=70 - 25 * min(j, 2),
                marker="s",
                color=colours[k],
                edgecolor="black",
                zorder=7 + 0.01 * j,
            )
        label = ", ".join(index.robots[k].id for k in ks)
        ax.annotate(
            label, (x, y), xytext=(6, 4), textcoords="offset points", fontsize=FONT - 1, zorder=8
        )


def draw_top_view(
    plan: Mapping[str, Any], path: str | Path, *, index: PlanIndex | None = None
) -> Path:
    """Draw the orchard from above with every robot's route; write a PNG to ``path``."""
    index = index if index is not None else index_plan(plan)
    n_robots = len(index.robots)
    colours = robot_colours(max(n_robots, 1))
    routes = [_route_xy(index, k) for k in range(n_robots)]
    x0, x1, y0, y1 = _extent(index, routes)
    axes_h = float(np.clip(AXES_W_IN * (y1 - y0) / max(x1 - x0, 1e-9), 2.6, 9.0))
    fig = new_figure(AXES_W_IN + LEGEND_W_IN + 0.9, axes_h + 1.2)
    ax = fig.add_axes(
        (
            0.7 / fig.get_figwidth(),
            0.6 / fig.get_figheight(),
            AXES_W_IN / fig.get_figwidth(),
            axes_h / fig.get_figheight(),
        )
    )
    big = len(index.tree_ids) > ALL_LABELS_MAX or n_robots > 8
    _draw_orchard(ax, index, big)
    lw = 0.9 if big else 1.5
    for k, xy in enumerate(routes):
        ax.add_collection(LineCollection([xy], colors=[colours[k]], linewidths=lw, zorder=3))
    if len(index.zone_center):
        zc = [colours[k] if k >= 0 else (0.5, 0.5, 0.5, 1.0) for k in index.zone_robot]
        ax.scatter(
            index.zone_center[:, 0],
            index.zone_center[:, 1],
            s=4 if big else 22,
            c=zc,
            edgecolors="none" if big else "black",
            lw=0 if big else 0.6,
            zorder=5,
        )
    _draw_depots(ax, index, colours)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box", anchor="W")
    metres_axis(ax.xaxis, "x", x0, x1)
    metres_axis(ax.yaxis, "y", y0, y1)
    ax.tick_params(labelsize=FONT - 1)
    ax.grid(True, color=(0.9, 0.9, 0.9), lw=0.5, zorder=0)
    ax.set_axisbelow(True)
    ax.set_title(
        f"{index.name}: {count(len(index.tree_ids), 'tree')}, "
        f"{count(len(index.zone_ids), 'zone')}, {count(n_robots, 'robot')}, "
        f"makespan {format_s(index.makespan_s)}",
        fontsize=TITLE_FONT,
        loc="left",
    )
    handles: list[Any] = [
        Line2D(
            [],
            [],
            color=colours[k],
            lw=2.0,
            label=f"{r.id}  {format_s(r.finish_s)}  ({len(r.steps)} zones)",
        )
        for k, r in enumerate(index.robots)
    ]
    handles += [Patch(facecolor=ROW_RGBA, label="tree row")] if index.rows else []
    handles += [
        Line2D([], [], ls="", marker="o", color=TREE_RGBA, label="tree"),
        Line2D([], [], ls="", marker="o", ms=3, color="grey", label="zone centre"),
        Line2D([], [], ls="", marker="s", color="white", mec="black", label="depot"),
    ]
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        fontsize=FONT - 1,
        title="robot  finish  (zones)",
        title_fontsize=FONT - 1,
        frameon=False,
    )
    return save_png(fig, path)
