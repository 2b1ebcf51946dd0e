"""World files (TOML): load a world by catalog name or path, list the catalog.

Schema (every length in metres; unknown keys are errors)::

    name = "demo"            # optional, default: the file name without .toml
    description = "..."      # optional one-line description (shown by list_worlds)
    seed = 7                 # optional, integer >= 0, default 0

    # exactly one of [orchard], [tree] or [[tree]] (a list of trees from files)

    [orchard]                # a block of rows of procedural trees
    rows = 2                 # required, integer >= 1
    trees_per_row = 3        # required, integer >= 1
    row_spacing_m = 3.5      # required, > 0 (row to row, across y)
    tree_spacing_m = 1.0     # required, >= 0.36 (tree to tree along the row, x)
    form = "tall-spindle"    # required: tall-spindle | fruiting-wall | wide
    headland_m = 5.0         # optional, > 0 (robots turn there), default 5.0
    missing = [[1, 2]]       # optional [row, position] pairs without a tree
    missing_fraction = 0.0   # optional, in [0, 1): seeded share of extra gaps
    origin = [0.0, 0.0]      # optional x, y of row 0's first tree

    [tree]                   # one tree, given by exactly one of (free-standing, or a
                             # row of its own when shaped like one: a hedge given whole,
                             # orchard/world/given.py; then row_spacing_m and
                             # headland_m may be given at the top level):
    preset = "paper-tree"    #   a preset (paper-tree: 349 apples, HOPP-like)
    form = "wide"            #   a procedural form, with optional n_apples = 300
    apples_csv = "a.csv"     #   files: apples_csv and/or whole_obj, optional wood_mesh,
    wood_mesh = "tree.ply"   #   units = "m" | "cm" | "mm" | "ft" | "in" (default m);
    whole_obj = "tree.obj"   #   relative paths resolve against the TOML file's folder;
    ground_z = 0.0           #   files: the ground's z in the files (units), default 0
    wood_up = "z"            #   files: wood_mesh's up axis, "z" (default) or "y" (glTF)
    id = "t0"                # optional tree id, default "t0"

    # or a block of trees from files, each in its row (rows in any direction; see
    # orchard/world/planted.py for how rows and spacings are found and checked):
    row_spacing_m = 3.5      # optional (required for a single row)
    headland_m = 5.0         # optional, > 0, default 5.0
    [[tree]]
    id = "r0t0"              # optional, default "t<k>" (k = its place in the file)
    row = 0                  # required, integer >= 0, rows numbered south to north
    apples_csv = "r0t0.csv"  # and the file keys of [tree]

    # the ground (any world; orchard/world/terrain.py): optional, default "auto", the
    # ground the wood shows when it slopes more than 0.5 m, else flat at z = 0
    ground = "auto"          # or "wood" (always the wood's) or "flat" (z = 0), or:
    [ground]                 # surveyed ground points
    csv = "ground.csv"       #   x, y, z per line (header optional)
    units = "m"              #   optional, default m
    ground_z = 0.0           #   optional, subtracted, as a tree's ground_z

Every problem raises :class:`~orchard.errors.InputError` whose message starts
with the TOML file's path.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from orchard.catalog import catalog_dir, catalog_names, resolve
from orchard.errors import InputError
from orchard.world.given import given_tree_world
from orchard.world.ground import Ground
from orchard.world.loaders import UP_AXES, tree_from_files
from orchard.world.orchard import single_tree_world, tile_orchard
from orchard.world.planted import planted_world
from orchard.world.procedural import FORMS, grow_tree, paper_tree
from orchard.world.terrain import MODES, load_ground_csv, with_ground
from orchard.world.tree import MAX_ID_CHARS, PLAIN_ID, Tree, World
from orchard.world.units import UNITS_M

PRESETS = ("paper-tree",)
WORLD_NAME = re.compile(r"[^./\\\x00-\x1f\x7f][^/\\\x00-\x1f\x7f]{0,99}")
_TOP_KEYS = {
    "name", "description", "seed", "orchard", "tree", "row_spacing_m", "headland_m", "ground",
}  # fmt: skip
_GROUND_KEYS = {"csv", "units", "ground_z"}
_ORCHARD_KEYS = {
    "rows",
    "trees_per_row",
    "row_spacing_m",
    "tree_spacing_m",
    "form",
    "headland_m",
    "missing",
    "missing_fraction",
    "origin",
}
_ORCHARD_REQUIRED = ("rows", "trees_per_row", "row_spacing_m", "tree_spacing_m", "form")
_TREE_KEYS = {
    "preset", "form", "n_apples", "apples_csv", "wood_mesh", "whole_obj", "units", "ground_z", "id",
    "row", "wood_up",
}  # fmt: skip
_FILE_KEYS = ("apples_csv", "wood_mesh", "whole_obj")
_TYPE_NAMES = {
    int: "an integer",
    float: "a number",
    str: "a string",
    list: "a list",
    dict: "a table",
}


def _read(path: Path) -> dict[str, Any]:
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"malformed TOML: {exc}", path) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror}", path) from None


def _unknown(table: dict[str, Any], allowed: set[str], where: str, path: Path) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        names = ", ".join(repr(k) for k in extra)
        raise InputError(
            f"unknown key(s) {names} in {where} (allowed: {', '.join(sorted(allowed))})", path
        )


def _typed(
    table: dict[str, Any], key: str, kind: type | tuple[type, ...], where: str, path: Path
) -> Any:
    value = table[key]
    bad = isinstance(value, bool) and kind is not bool
    if bad or not isinstance(value, kind):
        kinds = (kind,) if isinstance(kind, type) else kind
        names = " or ".join(_TYPE_NAMES.get(k, k.__name__) for k in kinds)
        if kinds == (int, float):
            names = "a number"
        raise InputError(f"{where}{key} must be {names}, got {value!r}", path)
    return value


def _file(table: dict[str, Any], key: str, path: Path, where: str = "[tree] ") -> Path | None:
    if key not in table:
        return None
    text = _typed(table, key, str, where, path)
    file = Path(text).expanduser()
    if not file.is_absolute():
        file = path.parent / file
    if not file.is_file():
        raise InputError(f"{where}{key} file not found: {file}", path)
    return file


def _orchard(name: str, seed: int, table: dict[str, Any], path: Path) -> World:
    _unknown(table, _ORCHARD_KEYS, "[orchard]", path)
    lacking = [k for k in _ORCHARD_REQUIRED if k not in table]
    if lacking:
        raise InputError(f"[orchard] lacks required key(s) {', '.join(lacking)}", path)
    w = "[orchard] "
    number = (int, float)
    args: dict[str, Any] = {
        "rows": _typed(table, "rows", int, w, path),
        "trees_per_row": _typed(table, "trees_per_row", int, w, path),
        "row_spacing_m": _typed(table, "row_spacing_m", number, w, path),
        "tree_spacing_m": _typed(table, "tree_spacing_m", number, w, path),
        "form": _typed(table, "form", str, w, path),
        "headland_m": _typed(table, "headland_m", number, w, path)
        if "headland_m" in table
        else 5.0,
    }
    if "missing" in table:
        args["missing"] = [
            tuple(p) if isinstance(p, list) else p for p in _typed(table, "missing", list, w, path)
        ]
    if "missing_fraction" in table:
        args["missing_fraction"] = _typed(table, "missing_fraction", number, w, path)
    if "origin" in table:
        origin = _typed(table, "origin", list, w, path)
        if len(origin) != 2 or not all(
            isinstance(v, number) and not isinstance(v, bool) for v in origin
        ):
            raise InputError(f"[orchard] origin must be two numbers [x, y], got {origin!r}", path)
        args["origin"] = tuple(float(v) for v in origin)
    try:
        return tile_orchard(name, seed=seed, **args)
    except InputError as exc:
        raise InputError(f"[orchard] {exc.problem}", path) from None


def _tree(seed: int, table: dict[str, Any], path: Path, where: str = "[tree]") -> Tree:
    """The tree of a ``[tree]`` table (``where``: how messages name it, e.g. the
    ``[[tree]]`` entry of a block)."""
    _unknown(table, _TREE_KEYS, where, path)
    w = f"{where} "
    tree_id = _typed(table, "id", str, w, path) if "id" in table else "t0"
    if not (PLAIN_ID.fullmatch(tree_id) and len(tree_id) <= MAX_ID_CHARS):
        raise InputError(
            f"{w}id {tree_id!r} must be 1-64 letters, digits, '_', '-' or '.', starting "
            "with a letter or digit (ids name files and apples: t12-a40)",
            path,
        )
    sources = [k for k in ("preset", "form") if k in table] + (
        ["files"] if any(k in table for k in _FILE_KEYS) else []
    )
    if len(sources) != 1:
        raise InputError(
            f"{w}needs exactly one of preset, form, or files (apples_csv / whole_obj / "
            f"wood_mesh), got {', '.join(sources) or 'none'}",
            path,
        )
    for key in ("units", "ground_z", "wood_up"):
        if sources[0] != "files" and key in table:
            raise InputError(f"{w}{key} applies to files only", path)
    if sources[0] != "form" and "n_apples" in table:
        raise InputError(f"{w}n_apples applies to procedural trees (form) only", path)
    try:
        if sources[0] == "preset":
            preset = _typed(table, "preset", str, w, path)
            if preset not in PRESETS:
                raise InputError(f"unknown preset {preset!r} (have: {', '.join(PRESETS)})")
            return replace(paper_tree(seed), id=tree_id)
        if sources[0] == "form":
            form = _typed(table, "form", str, w, path)
            if form not in FORMS:
                raise InputError(f"unknown tree form {form!r} (have: {', '.join(FORMS)})")
            n = _typed(table, "n_apples", int, w, path) if "n_apples" in table else None
            return grow_tree(form, seed=seed, tree_id=tree_id, n_apples=n)
        units = _typed(table, "units", str, w, path) if "units" in table else "m"
        if units not in UNITS_M:
            raise InputError(f"unknown unit {units!r} (use one of: {', '.join(UNITS_M)})")
        ground = (
            float(_typed(table, "ground_z", (int, float), w, path)) if "ground_z" in table else 0.0
        )
        up = _typed(table, "wood_up", str, w, path) if "wood_up" in table else "z"
        if up not in UP_AXES:
            raise InputError(f"unknown wood_up {up!r} (use one of: {', '.join(UP_AXES)})")
        files = {k: _file(table, k, path, w) for k in _FILE_KEYS}
        return tree_from_files(tree_id, units=units, ground_z=ground, wood_up=up, **files)
    except InputError as exc:  # one "[tree]" and one file name, however deep it was raised
        if exc.source == str(path):
            problem = exc.problem if exc.problem.startswith(w) else w + exc.problem
        else:
            problem = w + str(exc)
        raise InputError(problem, path) from None


def world_from_toml(path: str | Path) -> World:
    """The world a TOML file describes (schema in this module's docstring)."""
    path = Path(path)
    data = _read(path)
    _unknown(data, _TOP_KEYS, "the top level", path)
    mode, ground = _ground(data, path)
    world = _world(data, path)
    if not world.trees:
        raise InputError("the world has no trees (every position of its block is missing)", path)
    if world.n_apples == 0:
        raise InputError(f"the world's {len(world.trees)} tree(s) hold no apples to pick", path)
    try:
        return with_ground(world, mode, ground)
    except InputError as exc:
        raise InputError(exc.problem, path) from None


def _ground(data: dict[str, Any], path: Path) -> tuple[str, Ground | None]:
    """``ground``: a mode (``"auto"``, ``"wood"``, ``"flat"``) or a table naming a CSV of
    ground points (``csv``, with ``units`` and ``ground_z`` as a tree's files have)."""
    if "ground" not in data:
        return "auto", None
    value = _typed(data, "ground", (str, dict), "", path)
    if isinstance(value, str):
        if value not in MODES:
            raise InputError(
                f"ground must be one of {', '.join(MODES)} or a table, got {value!r}", path
            )
        return value, None
    _unknown(value, _GROUND_KEYS, "[ground]", path)
    if "csv" not in value:
        raise InputError("[ground] needs csv (a file of ground points x, y, z)", path)
    file = _file(value, "csv", path, "[ground] ")
    units = _typed(value, "units", str, "[ground] ", path) if "units" in value else "m"
    z0 = (
        float(_typed(value, "ground_z", (int, float), "[ground] ", path))
        if "ground_z" in value
        else 0.0
    )
    if not np.isfinite(z0):
        raise InputError(f"[ground] ground_z must be finite, got {z0!r}", path)
    assert file is not None
    return "auto", load_ground_csv(file, units=units, ground_z=z0)


def _world(data: dict[str, Any], path: Path) -> World:
    name = _typed(data, "name", str, "", path) if "name" in data else path.stem
    if not WORLD_NAME.fullmatch(name) or name.strip(". ") == "":
        raise InputError(
            f"name {name!r} must be 1-100 characters without '/', '\\' or control "
            "characters, not starting with '.' (it names the default output folder)",
            path,
        )
    if "description" in data:
        _typed(data, "description", str, "", path)
    seed = _typed(data, "seed", int, "", path) if "seed" in data else 0
    if seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}", path)
    kinds = [k for k in ("orchard", "tree") if k in data]
    if len(kinds) != 1:
        raise InputError(
            f"a world needs exactly one [orchard] or [tree] table, got {len(kinds)}", path
        )
    if kinds[0] == "tree" and isinstance(data["tree"], list):
        return _planted(name, seed, data, path)
    table = _typed(data, kinds[0], dict, "", path)
    if kinds[0] == "orchard":
        for key in ("row_spacing_m", "headland_m"):
            if key in data:
                raise InputError(f"{key} at the top level applies to [[tree]] rows only", path)
        return replace(_orchard(name, seed, table, path), source=str(path))
    if "row" in table:
        raise InputError("[tree] row applies to [[tree]] rows only (a list of trees)", path)
    tree = _tree(seed, table, path)
    spacing, headland = _row_keys(data, path)
    try:
        world = given_tree_world(name, tree, spacing, headland, source=str(path))
    except InputError as exc:
        raise InputError(exc.problem, path) from None
    if world is not None:
        return world
    for key in ("row_spacing_m", "headland_m"):
        if key in data:
            raise InputError(
                f"{key} at the top level applies to rows only: [[tree]] rows, or a [tree] "
                "shaped like a row or holding rows (a hedge or a block given whole)",
                path,
            )
    return single_tree_world(name, tree, source=str(path))


def _row_keys(data: dict[str, Any], path: Path) -> tuple[float | None, float]:
    """The top level's ``row_spacing_m`` (None when not given) and ``headland_m``
    (default 5, > 0) of rows given from files."""
    number = (int, float)
    spacing = (
        float(_typed(data, "row_spacing_m", number, "", path)) if "row_spacing_m" in data else None
    )
    headland = float(_typed(data, "headland_m", number, "", path)) if "headland_m" in data else 5.0
    if not (np.isfinite(headland) and headland > 0):
        raise InputError(f"headland_m must be > 0, got {headland!r}", path)
    return spacing, headland


def _planted(name: str, seed: int, data: dict[str, Any], path: Path) -> World:
    """A block of given trees, one ``[[tree]]`` table each with its ``row``."""
    trees: list[tuple[int, Tree]] = []
    for k, table in enumerate(data["tree"]):
        if not isinstance(table, dict):
            raise InputError(f"[[tree]] {k + 1} must be a table, got {table!r}", path)
        if "row" not in table:
            raise InputError(f"[[tree]] {k + 1} lacks row (the row it stands in)", path)
        row = _typed(table, "row", int, f"[[tree]] {k + 1} ", path)
        if row < 0:
            raise InputError(f"[[tree]] {k + 1} row must be >= 0, got {row}", path)
        if any(key in table for key in ("preset", "form")):
            raise InputError(
                f"[[tree]] {k + 1}: trees in rows come from files (apples_csv, whole_obj), "
                "which hold their positions; for procedural rows use [orchard]",
                path,
            )
        entry = {key: v for key, v in table.items() if key != "row"}
        entry.setdefault("id", f"t{k}")
        trees.append((row, _tree(seed, entry, path, f"[[tree]] {k + 1} ({entry['id']!r})")))
    spacing, headland = _row_keys(data, path)
    try:
        world = planted_world(name, trees, row_spacing_m=spacing, headland_m=headland)
    except InputError as exc:
        raise InputError(exc.problem, path) from None
    return replace(world, source=str(path))


def load_world(name_or_path: str | Path) -> World:
    """A world from the catalog (``"demo"``) or from a TOML file path."""
    return world_from_toml(resolve("worlds", name_or_path))


def list_worlds() -> list[tuple[str, str]]:
    """(name, one-line description) of every world in the built-in catalog."""
    folder = catalog_dir("worlds")
    out = []
    for name in catalog_names("worlds"):
        description = _read(folder / f"{name}.toml").get("description", "")
        lines = str(description).strip().splitlines()
        out.append((name, lines[0] if lines else ""))
    return out
