"""Orchard blocks: rows of procedural trees, and single-tree worlds.

Row ``i`` runs along x at ``y = origin_y + i * row_spacing_m``; its tree at
position ``j`` stands at ``x = origin_x + j * tree_spacing_m`` with id
``t{i * trees_per_row + j}``. Missing trees leave gaps; ids never shift.
A row's ``x_start_m`` / ``x_end_m`` are its first and last planting
positions (j = 0 and j = trees_per_row - 1), whether or not a tree stands
there; a row whose trees are all missing is kept with no tree ids.
Each position's tree seed and its missing draw come from
``SeedSequence(seed, spawn_key=(i, j, ...))``, so a tree's geometry does not
depend on which other trees exist or how large the block is.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np

from orchard.errors import InputError
from orchard.world.procedural import FORMS, MIN_HALF_WIDTH_M, grow_tree
from orchard.world.tree import Row, Tree, World

SLOT_MARGIN_M = 0.03  # gap kept free on each side of a tree's slot along the row
_TREE_KEY, _MISSING_KEY = 0, 1


def _positive_int(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InputError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def _number(name: str, value: object, *, minimum: float, strict: bool) -> float:
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    v = float(value) if ok else float("nan")  # type: ignore[arg-type]
    if not (np.isfinite(v) and (v > minimum if strict else v >= minimum)):
        sign = ">" if strict else ">="
        raise InputError(f"{name} must be a number {sign} {minimum:g}, got {value!r}")
    return v


def _missing_set(missing: Iterable[Sequence[int]], rows: int, per_row: int) -> set[tuple[int, int]]:
    out: set[tuple[int, int]] = set()
    for pair in missing:
        ok = (
            isinstance(pair, list | tuple)
            and len(pair) == 2
            and all(isinstance(v, int | np.integer) and not isinstance(v, bool) for v in pair)
        )
        if not ok or not (0 <= pair[0] < rows and 0 <= pair[1] < per_row):
            raise InputError(
                f"missing entries must be [row, position] with 0 <= row < {rows} and "
                f"0 <= position < {per_row}, got {pair!r}"
            )
        out.add((int(pair[0]), int(pair[1])))
    return out


def position_seed(seed: int, row: int, position: int) -> int:
    """The seed of the tree planted at (row, position) of a block grown with ``seed``."""
    ss = np.random.SeedSequence(seed, spawn_key=(row, position, _TREE_KEY))
    return int(ss.generate_state(1, dtype=np.uint64)[0])


def _missing_draw(seed: int, row: int, position: int) -> float:
    ss = np.random.SeedSequence(seed, spawn_key=(row, position, _MISSING_KEY))
    return float(np.random.default_rng(ss).random())


def tile_orchard(
    name: str,
    *,
    rows: int,
    trees_per_row: int,
    row_spacing_m: float,
    tree_spacing_m: float,
    form: str,
    seed: int,
    headland_m: float,
    missing: Iterable[Sequence[int]] = (),
    missing_fraction: float = 0.0,
    origin: Sequence[float] = (0.0, 0.0),
) -> World:
    """A block of ``rows`` x ``trees_per_row`` procedural trees of one form.

    ``missing`` lists (row, position) pairs with no tree; ``missing_fraction``
    removes each other position with that probability (seeded per position).
    Canopies are confined to ``tree_spacing_m / 2 - 0.03`` m either side of
    their trunk along the row and must not reach the middle of the aisle.
    """
    rows = _positive_int("rows", rows)
    per_row = _positive_int("trees_per_row", trees_per_row)
    row_spacing = _number("row_spacing_m", row_spacing_m, minimum=0.0, strict=True)
    tree_spacing = _number("tree_spacing_m", tree_spacing_m, minimum=0.0, strict=True)
    headland = _number("headland_m", headland_m, minimum=0.0, strict=True)
    fraction = _number("missing_fraction", missing_fraction, minimum=0.0, strict=False)
    if fraction >= 1.0:
        raise InputError(f"missing_fraction must be < 1, got {missing_fraction!r}")
    if form not in FORMS:
        raise InputError(f"unknown tree form {form!r} (have: {', '.join(FORMS)})")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    half_width = tree_spacing / 2.0 - SLOT_MARGIN_M
    if half_width < MIN_HALF_WIDTH_M:
        raise InputError(
            f"tree_spacing_m must be at least {2 * (MIN_HALF_WIDTH_M + SLOT_MARGIN_M):g} m, "
            f"got {tree_spacing_m!r}"
        )
    ox, oy = (float(v) for v in origin)
    gaps = _missing_set(missing, rows, per_row)
    trees: list[Tree] = []
    row_list: list[Row] = []
    for i in range(rows):
        y = oy + i * row_spacing
        ids: list[str] = []
        for j in range(per_row):
            if (i, j) in gaps or (fraction > 0 and _missing_draw(int(seed), i, j) < fraction):
                continue
            tree = grow_tree(
                form,
                seed=position_seed(int(seed), i, j),
                tree_id=f"t{i * per_row + j}",
                base_xyz=(ox + j * tree_spacing, y, 0.0),
                half_width_x_m=half_width,
            )
            reach_y = float(np.max(np.abs(tree.bounds()[:, 1] - y)))
            if reach_y >= row_spacing / 2.0:
                raise InputError(
                    f"row_spacing_m={row_spacing_m!r} leaves no aisle: {form} canopies reach "
                    f"{reach_y:.2f} m across the row on each side"
                )
            trees.append(replace(tree, row=i))
            ids.append(tree.id)
        row_list.append(Row(i, y, ox, ox + (per_row - 1) * tree_spacing, tuple(ids)))
    return World(
        name=name,
        trees=tuple(trees),
        rows=tuple(row_list),
        row_spacing_m=row_spacing,
        tree_spacing_m=tree_spacing,
        headland_m=headland,
    )


def single_tree_world(name: str, tree: Tree, source: str = "") -> World:
    """A world holding one free-standing tree and no rows (the HOPP setting)."""
    return World(name=name, trees=(tree,), source=source)
