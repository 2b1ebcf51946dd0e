"""3D view of one tree: its wood, apples by zone, zone centres and the shoulder path."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from orchard.report.clip import clip_segments
from orchard.report.draw_data import PlanIndex, index_plan
from orchard.report.style import (
    FONT,
    MOVE_RGBA,
    TITLE_FONT,
    WOOD_RGBA,
    count,
    metres_axis,
    new_figure,
    save_png,
    zone_colours,
)
from orchard.report.wood import MAX_WOOD_FACES, MeshWood, Wood, as_wood

__all__ = ["MAX_WOOD_FACES", "draw_tree_view", "tree_wood"]

PAD_M = 0.25
MIN_WIDTH = 0.55


def tree_wood(index: PlanIndex, obstacles: trimesh.Trimesh, tree: int) -> np.ndarray:
    """Triangles ``(m, 3, 3)`` of the wood nearest (in x/y) to tree ``tree``'s base."""
    return MeshWood(obstacles).tree_triangles(index, tree)


def _tree_steps(index: PlanIndex, tree: int) -> list[tuple[int, Any]]:
    """(robot, step) for every route step that works one of ``tree``'s zones."""
    return [
        (k, s)
        for k, robot in enumerate(index.robots)
        for s in robot.steps
        if s.zone >= 0 and index.zone_tree[s.zone] == tree
    ]


def _box(parts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    pts = np.vstack([p for p in parts if len(p)] or [np.zeros((1, 3))])
    lo, hi = pts.min(axis=0) - PAD_M, pts.max(axis=0) + PAD_M
    lo[2] = min(lo[2], 0.0)
    # Thin trees get a wider box (x/y at least MIN_WIDTH of the height): room for the aisle.
    grow = np.maximum(MIN_WIDTH * (hi[2] - lo[2]) - (hi[:2] - lo[:2]), 0.0) / 2
    lo[:2] -= grow
    hi[:2] += grow
    return lo, hi


def _zone_labels(index: PlanIndex, steps: list[tuple[int, Any]]) -> dict[int, str]:
    """Visiting order per unit: ``S1, S2, ...`` on the south side, ``N1, ...`` on the north."""
    labels: dict[int, str] = {}
    count: dict[str, int] = {}
    for _, s in steps:
        side = s.unit.split(":")[-1][:1].upper() if s.unit else ""
        count[s.unit] = count.get(s.unit, 0) + 1
        labels[s.zone] = f"{side}{count[s.unit]}"
    return labels


def _draw_paths(ax: Any, steps: list[tuple[int, Any]], lo: np.ndarray, hi: np.ndarray) -> int:
    styles = {"straight": ("-", 1.4), "detour": ("-", 2.4), "drive": ("--", 1.2)}
    detours = 0
    for status, (ls, lw) in styles.items():
        segs = [
            np.stack([s.path[:-1], s.path[1:]], axis=1)
            for _, s in steps
            if (s.status if s.status in styles else "straight") == status and len(s.path) > 1
        ]
        detours += len(segs) if status == "detour" else 0
        if not segs:
            continue
        clipped = clip_segments(np.concatenate(segs), lo, hi)
        if len(clipped):
            ax.add_collection3d(
                Line3DCollection(
                    clipped, colors=[MOVE_RGBA[status]], linewidths=lw, linestyles=ls, zorder=3
                )
            )
    return detours


def draw_tree_view(
    plan: Mapping[str, Any],
    obstacles: Wood | trimesh.Trimesh,
    tree_id: str,
    path: str | Path,
    *,
    index: PlanIndex | None = None,
) -> Path:
    """Draw tree ``tree_id`` of ``plan`` in 3D; write a PNG to ``path``. The wood comes
    from ``obstacles``: an obstacle mesh or any :class:`~orchard.report.wood.Wood`."""
    index = index if index is not None else index_plan(plan)
    tree = index.tree_index(tree_id)
    wood = as_wood(obstacles).tree_triangles(index, tree)
    apples = np.flatnonzero(index.apple_tree == tree)
    zones = np.flatnonzero(index.zone_tree == tree)
    steps = _tree_steps(index, tree)
    lo, hi = _box([index.apple_xyz[apples], index.zone_center[zones], wood.reshape(-1, 3)])

    fig = new_figure(8.0, 7.6)
    ax: Any = fig.add_axes((0.0, 0.02, 0.82, 0.9), projection="3d", computed_zorder=False)
    if len(wood):
        ax.add_collection3d(
            Poly3DCollection(wood, facecolors=[(*WOOD_RGBA[:3], 0.22)], edgecolors="none", zorder=1)
        )
    palette = zone_colours()
    zone_of = index.apple_zone[apples]
    picked = zone_of >= 0
    colour = np.zeros((len(apples), palette.shape[1]))
    colour[picked] = palette[index.zone_rank[zone_of[picked]] % len(palette)]  # none: no zones
    ax.scatter(
        *index.apple_xyz[apples[picked]].T, s=9, c=colour[picked], depthshade=False, lw=0, zorder=2
    )
    if (~picked).any():
        ax.scatter(
            *index.apple_xyz[apples[~picked]].T,
            s=14,
            c=[(0.25, 0.25, 0.25)],
            marker="x",
            linewidths=0.8,
            depthshade=False,
            zorder=2,
        )
    detours = _draw_paths(ax, steps, lo, hi)
    if len(zones):
        zc = palette[index.zone_rank[zones] % len(palette)]
        ax.scatter(
            *index.zone_center[zones].T,
            s=90,
            c=zc,
            edgecolors="black",
            lw=1.0,
            depthshade=False,
            zorder=4,
        )
    for z, label in _zone_labels(index, steps).items():
        ax.text(
            *(index.zone_center[z] + [0.0, 0.0, 0.07]),
            label,
            fontsize=FONT - 2,
            zorder=5,
            ha="center",
            va="bottom",
        )

    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo), zoom=0.95)
    ax.view_init(elev=18, azim=-62)
    for d, (name, axis) in enumerate((("x", ax.xaxis), ("y", ax.yaxis), ("z", ax.zaxis))):
        axis.set_label_text(f"{name} (m)", fontsize=FONT)
        axis.set_tick_params(labelsize=FONT - 2)
        if name != "z":
            axis.set_major_locator(MaxNLocator(5, steps=[1, 2, 5, 10]))
            metres_axis(axis, name, float(lo[d]), float(hi[d]))
    robots = [index.robots[k].id for k in sorted({k for k, _ in steps})]
    fig.suptitle(
        f"{index.name}: tree {tree_id}: {count(len(apples), 'apple')} "
        f"({int((~picked).sum())} unreachable), {count(len(zones), 'zone')}, "
        f"{count(detours, 'OMPL detour')}\n"
        f"worked by {', '.join(robots) if robots else 'no robot'}",
        fontsize=TITLE_FONT,
        x=0.03,
        ha="left",
    )
    handles = [
        Line2D([], [], ls="", marker="o", ms=4, color=palette[0], label="apple (colour: zone)"),
        Line2D([], [], ls="", marker="x", color=(0.25, 0.25, 0.25), label="unreachable apple"),
        Line2D(
            [],
            [],
            ls="",
            marker="o",
            ms=9,
            color=palette[1],
            mec="black",
            label="zone centre (visit order)",
        ),
        Line2D([], [], color=MOVE_RGBA["straight"], lw=1.4, label="straight shoulder move"),
        Line2D([], [], color=MOVE_RGBA["detour"], lw=2.4, label="OMPL detour"),
        Line2D([], [], color=MOVE_RGBA["drive"], lw=1.2, ls="--", label="from / to the aisle"),
        Line2D([], [], color=WOOD_RGBA, lw=4, alpha=0.4, label="wood"),
    ]
    fig.legend(
        handles=handles,
        loc="upper right",
        bbox_to_anchor=(0.995, 0.9),
        fontsize=FONT - 1,
        frameon=False,
    )
    return save_png(fig, path)
