"""Shared look of the pictures: palettes, figure making and deterministic PNG saving.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas, never
pyplot: nothing global changes, and the same input gives the same PNG bytes.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter
from PIL import Image

from orchard.errors import InputError

DPI = 120
PNG_COLOURS = 256
FONT = 9.0
TITLE_FONT = 11.0
WOOD_RGBA = (0.55, 0.40, 0.25, 1.0)
TREE_RGBA = (0.36, 0.25, 0.13, 1.0)
ROW_RGBA = (0.42, 0.62, 0.30, 0.30)
MOVE_RGBA = {
    "straight": (0.15, 0.15, 0.15, 1.0),
    "detour": (0.85, 0.10, 0.10, 1.0),
    "drive": (0.45, 0.45, 0.45, 1.0),
}

# Robots: strong distinct colours first (tab10 without grey), then their light partners.
# Red is left out: it marks OMPL detours in every picture.
_ROBOTS = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
    "#17becf", "#393b79", "#637939", "#aec7e8", "#ffbb78", "#98df8a", "#c5b0d5",
    "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5",
]  # fmt: skip
# Zones: a qualitative palette; neighbouring zone indices get distant colours.
_ZONES = [
    "#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6",
    "#bfef45", "#469990", "#9a6324", "#800000", "#000075", "#808000", "#dcbeff",
]  # fmt: skip


def robot_colours(n: int) -> list[tuple[float, float, float, float]]:
    """``n`` robot colours: distinct hand-picked ones up to 18, then golden-angle hues."""
    if n <= len(_ROBOTS):
        return [to_rgba(c) for c in _ROBOTS[:n]]
    from matplotlib.colors import hsv_to_rgb

    hues = (np.arange(n) * 0.618033988749895) % 1.0
    rgb = hsv_to_rgb(np.column_stack([hues, np.full(n, 0.75), np.full(n, 0.85)]))
    return [(float(r), float(g), float(b), 1.0) for r, g, b in rgb]


def zone_colours() -> np.ndarray:
    """The zone palette as an ``(k, 4)`` RGBA array (index with ``i % k``)."""
    return np.array([to_rgba(c) for c in _ZONES])


def new_figure(width_in: float, height_in: float) -> Figure:
    """A figure on its own Agg canvas (no pyplot state)."""
    fig = Figure(figsize=(width_in, height_in), dpi=DPI, facecolor="white")
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as a 256-colour PNG without metadata (identical figures give identical
    bytes; the palette keeps busy pictures small). zlib's default level: ``optimize``
    (level 9 and a search) took 9x as long for 3-15 % fewer bytes (the farm's top view:
    252 ms for 218 KB against 27 ms for 225 KB)."""
    path = Path(path)
    canvas = fig.canvas
    assert isinstance(canvas, FigureCanvasAgg)
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[..., :3]
    image = Image.fromarray(np.ascontiguousarray(rgb)).quantize(
        PNG_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        image.save(path, format="PNG", compress_level=6)
    except OSError as exc:
        raise InputError(f"cannot write picture: {exc.strerror}", path) from None
    return path


def local_origin(lo: float, hi: float) -> float:
    """A round origin for an axis that lies far from 0 (map coordinates), else 0: the
    hundred metres at or below ``lo`` when ``lo`` or ``hi`` is 1 km or more from 0."""
    if max(abs(lo), abs(hi)) < 1000.0:
        return 0.0
    return math.floor(lo / 100.0) * 100.0


def metres_axis(axis: Any, name: str, lo: float, hi: float) -> None:
    """Label ``axis`` "``name`` (m)"; on map coordinates, ticks count from
    :func:`local_origin`, named in the label, instead of matplotlib's offset text."""
    origin = local_origin(lo, hi)
    if not origin:
        axis.set_label_text(f"{name} (m)", fontsize=FONT)
        return
    axis.set_label_text(f"{name} - {origin:,.0f} (m)", fontsize=FONT)
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v - origin:g}"))


def format_s(seconds: float) -> str:
    """``1:02:03`` or ``2:03.4`` (h:mm:ss or m:ss.s)."""
    h, rest = divmod(float(seconds), 3600.0)
    m, s = divmod(rest, 60.0)
    return f"{int(h)}:{int(m):02d}:{int(s):02d}" if h else f"{int(m)}:{s:04.1f}"


def count(n: int, noun: str) -> str:
    """``1 tree``, ``3 trees``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def time_unit(span_s: float) -> tuple[str, float]:
    """A readable time unit for a span: (name, seconds per unit)."""
    if span_s > 3 * 3600:
        return "h", 3600.0
    if span_s > 600:
        return "min", 60.0
    return "s", 1.0
