"""Real trees from files: apple positions (CSV), wood meshes, whole OBJ models.

Apple CSV format (``load_apples_csv``):

- one apple per line: ``x, y, z`` and optionally a fourth size column;
  fields separated by commas, semicolons, tabs or spaces (decided by the
  first data line); blank lines and lines starting with ``#`` are skipped;
- an optional header line names the columns in any order: ``x``, ``y``,
  ``z`` and at most one of ``r`` / ``radius`` / ``rad`` (a radius) or
  ``d`` / ``diameter`` / ``diam`` / ``dia`` (a diameter); names are
  case-insensitive and may carry a unit suffix that is ignored (``x_cm``,
  ``radius (mm)``); other named columns (ids, labels, colours: with ``g`` and
  ``b`` beside it, ``r`` is red, not a radius) are skipped,
  except a size that does not say whether it is a radius or a diameter
  (``size``, ``width``, ``caliber``: refused); without a header a fourth
  column is a radius;
- ``units`` (m, cm, mm, ft, in) applies to every length, sizes included;
  apples without a size get ``default_radius_m``;
- numbers use a decimal point; a file with decimal commas (``1,5;2,3;1,7``)
  is refused with a message saying so.

Refused as implausible (the message quotes the value): a radius outside
:data:`APPLE_RADIUS_RANGE_M` (e.g. a 4th column of ids read as radii), the
same apple twice (same x, y, z), apples spread wider than
:data:`MAX_SPAN_M` horizontally or :data:`MAX_HEIGHT_SPAN_M` vertically, and apples
whose heights are not heights above the ground at z = 0 (the lowest apple higher than
:data:`MAX_LOWEST_APPLE_M`, e.g. z given as an elevation above sea level, or apples
more than :data:`MAX_BELOW_GROUND_M` below the ground, e.g. a y-up file): the message
names the lowest wood point, and ``ground_z`` (the ground's z in the file, subtracted
from every z) fixes the first.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import trimesh

from orchard.errors import InputError
from orchard.world.meshes import triangle_meshes
from orchard.world.obj_split import split_apple_obj
from orchard.world.tree import Tree
from orchard.world.units import unit_factor

MAX_FLOAT32_STEP_M = 0.01  # coarser single-precision steps than this are refused
UP_AXES = ("z", "y")  # a wood mesh's up axis: orchard's, or glTF's
LYING_TOP_M = 1.5  # wood whose top is this far below the highest apple, and
LYING_RATIO = 1.5  # that spans this many times wider than tall, lies on its side
TRUNK_SPREAD_M = 0.35  # lowest wood spread wider than this is not a trunk's foot
TRUNK_SLICE_M = 0.1  # slices of wood searched for the trunk
TRUNK_SEARCH_M = 1.5  # up to this far above the lowest wood
APPLE_RADIUS_RANGE_M = (0.005, 0.125)  # 1 cm to 25 cm across
MAX_SPAN_M = 10_000.0  # no orchard block is 10 km across
MAX_HEIGHT_SPAN_M = 100.0  # no apple tree is 100 m tall
MAX_LOWEST_APPLE_M = 15.0  # no tree's lowest apple hangs higher above the ground
MAX_BELOW_GROUND_M = 0.25  # scan noise below the ground, not apples under it
MAX_WOOD_FACES = 5_000_000  # 1.2 million took 2.2 GB and 23 s (docs/inputs.md)
MAX_WOOD_GAP_M = 5.0  # apples hang on their wood: a mesh farther off is another place
# apples hang on their wood, so wood spanning less than this share of its apples' spread
# is in other units (a metre mesh read as centimetres spans a hundredth)
MIN_WOOD_SPAN_SHARE = 0.05
MIN_SPREAD_FOR_SPAN_M = 0.5  # apples spread less than this say nothing of the wood's size
MAX_GROUND_Z_M = 10_000.0  # no orchard grows 10 km above or below sea level

_RADIUS_NAMES = {"r", "radius", "rad"}
_DIAMETER_NAMES = {"d", "diameter", "diam", "dia"}
_AMBIGUOUS_SIZE_NAMES = {"size", "width", "caliber", "calibre"}
_MESH_TYPES = ("obj", "ply", "stl", "glb", "gltf", "off")


def _separator(line: str) -> str | None:
    """The line's field separator (None: white space), ignoring quoted text: a tab or a
    semicolon before a comma (with them, a comma is a decimal comma)."""
    bare = re.sub(r'"[^"]*"', '""', line)
    for sep in ("\t", ";", ","):
        if sep in bare:
            return sep
    return None


def _split(line: str) -> list[str]:
    """The fields of a line; a quoted field may hold the separator (``"Gala, ripe"``)."""
    sep = _separator(line)
    if '"' in line:
        fields = next(csv.reader([line], delimiter=sep or " ", skipinitialspace=True))
        fields = [f.strip() for f in fields]
        return fields if sep else [f for f in fields if f]
    if sep:
        return [f.strip() for f in line.split(sep)]
    # white space: a unit in brackets stays with its column's name (``x [m] y [m]``)
    return re.findall(r"[^\s\[(]\S*(?:\s+[\[(][^\])]*[\])])?|\S+", line)


def _column_name(field: str) -> str:
    name = field.strip().strip('"').strip("'").lower()
    return re.split(r"[\s_(\[]", name, maxsplit=1)[0]


_DECIMAL_COMMA = re.compile(r"[-+]?\d*,\d+([eE][-+]?\d+)?")
_SPLIT_DECIMAL = re.compile(r"[-+]?\d+\s+[-+]?\d+([eE][-+]?\d+)?")


def _decimal_comma(text: str) -> bool:
    """``1,5;2,3;1,7`` (a field that is a number with a decimal comma, fields split by
    ``;`` or a tab) or ``1,5 2,3 1,7`` (split at its commas, a field that is one number's
    decimals and the next one's units); a date beside comma-separated numbers is not."""
    sep = _separator(text)
    if sep == ",":
        return any(_SPLIT_DECIMAL.fullmatch(f) for f in _split(text)[1:-1])
    return any(_DECIMAL_COMMA.fullmatch(f) for f in _split(text))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _header_columns(fields: list[str], path: Path, line_no: int) -> tuple[list[int], str | None]:
    """Column indices of x, y, z, then the size column (if any) and its kind."""
    names = [_column_name(f) for f in fields]
    if {"r", "g", "b"} <= set(names):  # a point cloud's colour channels, not a radius
        names = ["red" if n == "r" else n for n in names]
    index: dict[str, int] = {}
    kind: str | None = None
    for i, (raw, name) in enumerate(zip(fields, names, strict=True)):
        key = name
        if name in _RADIUS_NAMES or name in _DIAMETER_NAMES:
            key = "size"
            if kind is not None:
                raise InputError(f"line {line_no}: more than one size column ({raw!r})", path)
            kind = "radius" if name in _RADIUS_NAMES else "diameter"
        elif name in _AMBIGUOUS_SIZE_NAMES:
            raise InputError(
                f"line {line_no}: column {raw!r}: is it a radius or a diameter? name it "
                "radius or diameter",
                path,
            )
        elif name not in ("x", "y", "z"):
            continue  # another column (an id, a label, a colour): not ours to read
        if key in index:
            raise InputError(f"line {line_no}: column {raw!r} appears twice", path)
        index[key] = i
    missing = [c for c in ("x", "y", "z") if c not in index]
    if missing:
        raise InputError(f"line {line_no}: header lacks column(s) {', '.join(missing)}", path)
    cols = [index["x"], index["y"], index["z"]] + ([index["size"]] if kind else [])
    return cols, kind


def text_lines(path: Path) -> list[str]:
    """The lines of a text file as spreadsheets write them: UTF-8 (with or without a
    byte-order mark), UTF-16 with its mark (Excel's "Unicode text"), else a single-byte
    code page (cp1252, then Latin-1), whose digits and separators are ASCII: only the
    header's words (a degree sign, an umlaut) can differ, and they are only names."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror}", path) from None
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        encodings = ["utf-16"]
    else:
        encodings = ["utf-8-sig", "cp1252", "latin-1"]
    for encoding in encodings:
        try:
            return data.decode(encoding).splitlines()
        except UnicodeDecodeError:
            continue
    raise InputError(f"cannot read file: not text in {' or '.join(encodings)}", path)


def _fields(path: Path) -> Iterator[tuple[int, str, list[str]]]:
    """(line number, line, fields) of a CSV's lines that are neither blank nor comments;
    a line written with decimal commas is refused."""
    if not path.is_file():
        raise InputError("file not found", path)
    for line_no, line in enumerate(text_lines(path), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        if _decimal_comma(text):
            raise InputError(
                f"line {line_no}: numbers must use a decimal point, not a decimal comma: {text!r}",
                path,
            )
        yield line_no, text, _split(text)


def csv_rows(path: str | Path, what: str) -> np.ndarray:
    """Points ``(n, 3)`` (x, y, z, in the file's units) from a CSV of ``what``: the
    separators and comment lines of the apples' CSV; a header, when there is one, names
    x, y and z among any other columns; without one, exactly 3 columns."""
    path = Path(path)
    cols: list[int] | None = None
    width = 3
    rows: list[list[float]] = []
    for line_no, text, fields in _fields(path):
        if cols is None:
            names = [_column_name(f) for f in fields]
            if not any(_is_number(f) for f in fields):
                missing = [c for c in ("x", "y", "z") if names.count(c) != 1]
                if missing:
                    raise InputError(
                        f"line {line_no}: header needs one column each of x, y, z "
                        f"(missing or repeated: {', '.join(missing)})",
                        path,
                    )
                cols, width = [names.index(c) for c in ("x", "y", "z")], len(fields)
                continue
            cols = [0, 1, 2]
        if len(fields) != width:
            raise InputError(f"line {line_no}: expected {width} columns, got {len(fields)}", path)
        try:
            values = [float(fields[c]) for c in cols]
        except ValueError:
            raise InputError(f"line {line_no}: not a number in {text!r}", path) from None
        if not all(np.isfinite(values)):
            raise InputError(f"line {line_no}: values must be finite, got {text!r}", path)
        rows.append(values)
    if not rows:
        raise InputError(f"no {what} in file", path)
    return np.asarray(rows, dtype=np.float64)


def load_apples_csv(
    path: str | Path, units: str = "m", default_radius_m: float = 0.0375
) -> tuple[np.ndarray, np.ndarray]:
    """Apple centres (n, 3) and radii (n,) in metres from a CSV file (format above)."""
    path = Path(path)
    factor = unit_factor(units, path)
    if not (np.isfinite(default_radius_m) and default_radius_m > 0):
        raise InputError(f"default_radius_m must be > 0, got {default_radius_m!r}", path)
    cols: list[int] | None = None
    kind: str | None = None
    width = 0
    rows: list[list[float]] = []
    line_nos: list[int] = []
    for line_no, _, fields in _fields(path):
        if cols is None:
            if not any(_is_number(f) for f in fields):
                cols, kind = _header_columns(fields, path, line_no)
                width = len(fields)
                continue
            if len(fields) not in (3, 4):
                raise InputError(
                    f"line {line_no}: expected 3 columns (x, y, z) or 4 (x, y, z, radius), "
                    f"got {len(fields)}",
                    path,
                )
            width = len(fields)
            cols, kind = list(range(width)), ("radius" if width == 4 else None)
        if len(fields) != width:
            raise InputError(f"line {line_no}: expected {width} columns, got {len(fields)}", path)
        values = []
        for c in cols:
            try:
                v = float(fields[c])
            except ValueError:
                raise InputError(f"line {line_no}: not a number: {fields[c]!r}", path) from None
            if not np.isfinite(v):
                raise InputError(f"line {line_no}: value must be finite, got {fields[c]!r}", path)
            values.append(v)
        if kind is not None and values[3] <= 0:
            raise InputError(f"line {line_no}: {kind} must be > 0, got {fields[cols[3]]!r}", path)
        rows.append(values)
        line_nos.append(line_no)
    if not rows:
        raise InputError("no apples in file", path)
    data = np.asarray(rows, dtype=np.float64)
    xyz = data[:, :3] * factor
    if kind is None:
        radius = np.full(len(xyz), float(default_radius_m))
    else:
        radius = data[:, 3] * factor * (0.5 if kind == "diameter" else 1.0)
        _check_radii(radius, data[:, 3], kind, units, line_nos, path)
    _check_duplicates(data[:, :3], line_nos, path)
    return xyz, radius


def _check_radii(
    radius: np.ndarray,
    given: np.ndarray,
    kind: str,
    units: str,
    line_nos: list[int],
    path: Path,
) -> None:
    lo, hi = APPLE_RADIUS_RANGE_M
    bad = np.flatnonzero((radius < lo) | (radius > hi))
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"line {line_nos[i]}: {kind} {given[i]:g} {units} is not a plausible apple "
            f"{kind} (radius {lo:g}..{hi:g} m); is that column a {kind}, and are the units right?",
            path,
        )


def _check_duplicates(xyz: np.ndarray, line_nos: list[int], path: Path) -> None:
    _, first, inverse = np.unique(xyz, axis=0, return_index=True, return_inverse=True)
    repeats = np.flatnonzero(first[inverse.reshape(-1)] != np.arange(len(xyz)))
    if repeats.size:
        i = int(repeats[0])
        j = int(first[inverse.reshape(-1)[i]])
        where = ", ".join(f"{v:g}" for v in xyz[i])
        raise InputError(
            f"line {line_nos[i]} repeats the apple of line {line_nos[j]} at ({where}); "
            f"the file holds {len(repeats)} duplicate apple(s)",
            path,
        )


def check_apple_span(xyz: np.ndarray, source: str | Path | None = None) -> None:
    """Refuse apples spread wider than any orchard (usually wrong units or columns)."""
    span = xyz.max(axis=0) - xyz.min(axis=0)
    for d, axis in enumerate("xyz"):
        limit = MAX_HEIGHT_SPAN_M if axis == "z" else MAX_SPAN_M
        if span[d] > limit:
            raise InputError(
                f"apples span {span[d]:g} m in {axis} ({xyz[:, d].min():g} to "
                f"{xyz[:, d].max():g} m), more than the {limit:g} m any orchard spans; "
                "are the units right?",
                source,
            )


def check_apple_heights(
    xyz: np.ndarray, wood: np.ndarray, source: str | Path | None = None
) -> None:
    """Refuse apples whose z is not a height above the ground at z = 0 (see the module
    docstring); ``wood``: the wood's vertices, whose lowest point the message names."""
    low, high = float(xyz[:, 2].min()), float(xyz[:, 2].max())
    hint = f"; the lowest wood point is at z = {float(wood[:, 2].min()):g} m" if len(wood) else ""
    if low > MAX_LOWEST_APPLE_M:
        raise InputError(
            f"apples hang {low:g} to {high:g} m above the ground (z = 0), higher than any "
            f"orchard's lowest apple ({MAX_LOWEST_APPLE_M:g} m){hint}; if z is an "
            "elevation, give the ground's z with ground_z (--ground-z)",
            source,
        )
    if low < -MAX_BELOW_GROUND_M:
        below = int(np.count_nonzero(xyz[:, 2] < -MAX_BELOW_GROUND_M))
        raise InputError(
            f"{below} apple(s) lie below the ground (z = 0), the lowest at z = {low:g} m"
            f"{hint}; orchard expects z up with the ground at z = 0 (is the file y-up, or "
            "is the ground elsewhere? give its z with ground_z or --ground-z)",
            source,
        )


def load_wood_mesh(
    path: str | Path, units: str = "m", up: str = "z"
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (metres) and triangle faces of a wood mesh (OBJ, PLY, STL, GLB, ...).

    A file holding a scene of several parts is flattened with each part's
    transform applied. ``up``: the file's up axis, ``"z"`` (orchard's, the default) or
    ``"y"`` (glTF's convention, many photogrammetry and game tools): a y-up file's
    ``(x, y, z)`` becomes ``(x, -z, y)``, a right-handed turn about x.
    """
    path = Path(path)
    factor = unit_factor(units, path)
    if up not in UP_AXES:
        raise InputError(f"unknown up axis {up!r} (use one of: {', '.join(UP_AXES)})", path)
    if not path.is_file():
        raise InputError("file not found", path)
    if path.suffix.lower().lstrip(".") not in _MESH_TYPES:
        raise InputError(
            f"unsupported mesh type {path.suffix!r} (use one of: {', '.join(_MESH_TYPES)})", path
        )
    try:
        loaded = trimesh.load(path, process=False)
    except Exception as exc:  # trimesh raises many kinds for corrupt files
        raise InputError(f"cannot read mesh: {exc}", path) from None
    meshes = [m for m in triangle_meshes(loaded) if len(m.faces)]
    if not meshes:
        raise InputError("mesh holds no triangles", path)
    mesh = meshes[0] if len(meshes) == 1 else trimesh.util.concatenate(meshes)
    assert isinstance(mesh, trimesh.Trimesh)
    vertices = np.asarray(mesh.vertices, dtype=np.float64) * factor
    if up == "y":
        vertices = np.column_stack([vertices[:, 0], -vertices[:, 2], vertices[:, 1]])
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if not np.all(np.isfinite(vertices)):
        raise InputError("mesh has non-finite vertex coordinates", path)
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise InputError(
            f"faces must index vertices 0..{len(vertices) - 1}, "
            f"got {int(faces.min())}..{int(faces.max())}",
            path,
        )
    if len(faces) > MAX_WOOD_FACES:
        raise InputError(
            f"the wood has {len(faces):,} triangles; orchard checks every one exactly, which "
            f"takes about 2 GB of memory per million, so at most {MAX_WOOD_FACES:,} are "
            "planned: simplify the mesh first (quadric decimation keeps its shape to "
            "millimetres)",
            path,
        )
    used, faces = np.unique(faces, return_inverse=True)  # drop vertices no face uses
    vertices, faces = vertices[used], faces.reshape(-1, 3).astype(np.int64)
    check_wood_span(vertices, path)
    check_precision(np.asarray(mesh.vertices)[used], factor, path)
    return vertices, faces


def check_wood_span(vertices: np.ndarray, source: str | Path) -> None:
    """Refuse wood spread over more than ``MAX_SPAN_M`` across or ``MAX_HEIGHT_SPAN_M``
    in height (the wrong unit, or a stray point of a scan), naming the point farthest
    from the wood's median."""
    span = np.ptp(vertices, axis=0)
    for d, axis in enumerate("xyz"):
        limit = MAX_HEIGHT_SPAN_M if axis == "z" else MAX_SPAN_M
        if span[d] > limit:
            far = vertices[int(np.argmax(np.abs(vertices[:, d] - np.median(vertices[:, d]))))]
            raise InputError(
                f"the wood spans {span[d]:g} m in {axis}, more than the {limit:g} m any "
                f"orchard spans; its farthest point ({far[0]:g}, {far[1]:g}, {far[2]:g}) "
                "is a stray point, or the units are wrong",
                source,
            )


def check_wood_near(wood: np.ndarray, apples: np.ndarray, source: str | Path) -> None:
    """Refuse wood whose box lies more than ``MAX_WOOD_GAP_M`` from the apples' box:
    apples hang on their tree's wood, so such a mesh is in another frame or place."""
    if len(wood) == 0 or len(apples) == 0:
        return
    lo_w, hi_w = wood.min(axis=0), wood.max(axis=0)
    lo_a, hi_a = apples.min(axis=0), apples.max(axis=0)
    gap = float(np.linalg.norm(np.maximum(0.0, np.maximum(lo_w - hi_a, lo_a - hi_w))))
    if gap > MAX_WOOD_GAP_M:
        raise InputError(
            f"the wood lies {gap:g} m from the apples (wood x {lo_w[0]:g}..{hi_w[0]:g}, "
            f"y {lo_w[1]:g}..{hi_w[1]:g}, z {lo_w[2]:g}..{hi_w[2]:g} m; apples x "
            f"{lo_a[0]:g}..{hi_a[0]:g}, y {lo_a[1]:g}..{hi_a[1]:g}, z {lo_a[2]:g}..{hi_a[2]:g} "
            "m); are both files in the same frame and units?",
            source,
        )


def check_wood_scale(wood: np.ndarray, apples: np.ndarray, source: str | Path) -> None:
    """Refuse wood whose box spans less than ``MIN_WOOD_SPAN_SHARE`` of its apples' box
    (diagonals): apples hang on their tree's wood, so such a mesh is in other units."""
    if len(wood) == 0 or len(apples) == 0:
        return
    lo_w, hi_w = wood.min(axis=0), wood.max(axis=0)
    lo_a, hi_a = apples.min(axis=0), apples.max(axis=0)
    spread = float(np.linalg.norm(hi_a - lo_a))
    span = float(np.linalg.norm(hi_w - lo_w))
    if spread >= MIN_SPREAD_FOR_SPAN_M and span < MIN_WOOD_SPAN_SHARE * spread:
        w, a = (
            [f"{round(float(v), 6) + 0.0:.4g}" for v in (*lo, *hi)]
            for lo, hi in ((lo_w, hi_w), (lo_a, hi_a))
        )
        raise InputError(
            f"the wood spans {span:.3g} m but its apples {spread:.3g} m (wood x {w[0]}..{w[3]}, "
            f"y {w[1]}..{w[4]}, z {w[2]}..{w[5]} m; apples x {a[0]}..{a[3]}, y {a[1]}..{a[4]}, "
            f"z {a[2]}..{a[5]} m); are both files in the same units (one --units applies to "
            "both)?",
            source,
        )


def check_precision(raw: np.ndarray, factor: float, source: Path | str) -> None:
    """Refuse single-precision coordinates so far from the origin that their steps
    exceed ``MAX_FLOAT32_STEP_M`` (a float32 PLY in map coordinates: 0.5 m steps at
    5,000 km): the wood would be off by up to that much, and planned against as if
    exact. Coordinates all exactly representable in float32 count as float32."""
    if len(raw) == 0:
        return
    far = float(np.abs(raw).max())
    step_m = float(np.spacing(np.float32(far))) * factor
    if step_m <= MAX_FLOAT32_STEP_M:
        return
    if np.array_equal(raw.astype(np.float32).astype(np.float64), raw):
        raise InputError(
            f"every coordinate of the mesh is a single-precision (float32) value, up to "
            f"{far:g} from the origin, where those step by {step_m:g} m: the wood is only "
            "known to that; export it in double precision or nearer the origin (and the "
            "apples with it)",
            source,
        )


def check_wood_upright(wood: np.ndarray, apples: np.ndarray, source: Path | str, up: str) -> None:
    """Refuse wood lying on its side beside its apples: its top more than ``LYING_TOP_M``
    below the highest apple while it spans ``LYING_RATIO`` times wider than it stands
    tall (apples hang from their wood, so a tree's wood rises to them)."""
    if len(wood) == 0 or len(apples) == 0:
        return
    below = float(apples[:, 2].max() - wood[:, 2].max())
    extent = wood.max(axis=0) - wood.min(axis=0)
    across, tall = float(max(extent[0], extent[1])), float(extent[2])
    if below > LYING_TOP_M and across > LYING_RATIO * tall:
        other = "y" if up == "z" else "z"
        raise InputError(
            f"the wood lies on its side: its top is {below:.2f} m below the highest apple, "
            f"and it spans {across:.2f} m across but {tall:.2f} m up; is the mesh "
            f"{other}-up (glTF files are y-up)? orchard reads it {up}-up: give "
            f'wood_up = "{other}" (--wood-up {other})',
            source,
        )


def base_of(wood: np.ndarray, apples: np.ndarray, faces: np.ndarray | None = None) -> np.ndarray:
    """Trunk base guess: centre of the lowest 2 % of wood (else under the apples' centre).

    When that lowest wood is spread wider than a trunk (``TRUNK_SPREAD_M``: a scanned
    tree's file holding its patch of ground, a ground plane), the trunk is the lowest
    horizontal slice (``TRUNK_SLICE_M`` thick, within ``TRUNK_SEARCH_M`` of the lowest
    wood) whose wood is as narrow as a trunk: the base stands at its centre, on the
    lowest wood within ``TRUNK_SPREAD_M`` of it (the ground there). A slice holds the
    vertices of the ``faces`` (triangles of ``wood``) that reach into it, so a trunk
    meshed with vertices at its ends only still fills every slice; without faces, the
    vertices in it. Wood with no such slice (a hedge's posts along its row) keeps the
    first guess."""
    if not len(wood):
        return np.array([*apples[:, :2].mean(axis=0), 0.0])
    z = wood[:, 2]
    low = wood[z <= np.quantile(z, 0.02)]
    first = np.array([*np.median(low[:, :2], axis=0), float(z.min())])
    if _spread_m(low[:, :2]) <= TRUNK_SPREAD_M:
        return first
    z0 = float(z.min())
    tri = np.asarray(faces, dtype=np.int64).reshape(-1, 3) if faces is not None else None
    if tri is not None and len(tri) == 0:
        tri = None  # no faces: slice the vertices
    lo, hi = (z[tri].min(axis=1), z[tri].max(axis=1)) if tri is not None else (z, z)
    for k in range(int(round(TRUNK_SEARCH_M / TRUNK_SLICE_M))):
        a, b = z0 + k * TRUNK_SLICE_M, z0 + (k + 1) * TRUNK_SLICE_M
        hit = (lo < b) & (hi >= a)
        band = wood[np.unique(tri[hit])] if tri is not None else wood[hit]
        if len(band) >= 3 and _spread_m(band[:, :2]) <= TRUNK_SPREAD_M:
            xy = np.median(band[:, :2], axis=0)
            foot = np.linalg.norm(wood[:, :2] - xy, axis=1) <= TRUNK_SPREAD_M
            return np.array([*xy, float(z[foot].min())])
    return first


def _spread_m(xy: np.ndarray) -> float:
    """How far points spread horizontally: the 90th percentile of their distances from
    their median."""
    return float(np.quantile(np.linalg.norm(xy - np.median(xy, axis=0), axis=1), 0.9))


def tree_from_files(
    tree_id: str,
    apples_csv: str | Path | None = None,
    wood_mesh: str | Path | None = None,
    whole_obj: str | Path | None = None,
    units: str = "m",
    ground_z: float = 0.0,
    wood_up: str = "z",
) -> Tree:
    """A loaded tree: apples from ``apples_csv`` or ``whole_obj``, wood from the meshes.

    ``whole_obj`` (apples as separate parts, see :func:`split_apple_obj`)
    cannot be combined with ``apples_csv``; ``wood_mesh`` adds wood to either.
    Coordinates are used as they are (metres after ``units``; z up), except that
    ``ground_z`` (in ``units``) is subtracted from every z: the ground is at z = 0.
    ``base_xyz`` is estimated from the lowest wood. ``wood_up``: the up axis of
    ``wood_mesh`` (see :func:`load_wood_mesh`; the apples' is always z). Wood that lies
    on its side beside its apples (a y-up file read as z-up) is refused.
    """
    if not np.isfinite(ground_z):
        raise InputError(f"ground_z (--ground-z) {ground_z!r} is not a plausible ground height")
    if whole_obj is not None and apples_csv is not None:
        raise InputError("give apples either in apples_csv or in whole_obj, not both", whole_obj)
    if whole_obj is None and apples_csv is None:
        raise InputError(f"tree {tree_id!r} needs apples_csv or whole_obj")
    parts_v: list[np.ndarray] = []
    parts_f: list[np.ndarray] = []
    if whole_obj is not None:
        xyz, radius, v, f = split_apple_obj(whole_obj, units=units)
        parts_v.append(v)
        parts_f.append(f)
    else:
        assert apples_csv is not None
        xyz, radius = load_apples_csv(apples_csv, units=units)
    check_apple_span(xyz, apples_csv if apples_csv is not None else whole_obj)
    if wood_mesh is not None:
        v, f = load_wood_mesh(wood_mesh, units=units, up=wood_up)
        check_wood_near(v, xyz, wood_mesh)
        check_wood_scale(v, xyz, wood_mesh)
        check_wood_upright(v, xyz, wood_mesh, wood_up)
        parts_v.append(v)
        parts_f.append(f)
    offset = np.cumsum([0] + [len(v) for v in parts_v])
    vertices = np.vstack(parts_v) if parts_v else np.zeros((0, 3))
    if ground_z:
        ground_m = ground_z * unit_factor(units, None)  # units already checked by the loaders
        if abs(ground_m) > MAX_GROUND_Z_M:
            raise InputError(f"ground_z (--ground-z) {ground_z!r} is not a plausible ground height")
        shift = np.array([0.0, 0.0, ground_m])
        xyz, vertices = xyz - shift, vertices - shift
    check_apple_heights(xyz, vertices, apples_csv if apples_csv is not None else whole_obj)
    faces = (
        np.vstack([f + o for f, o in zip(parts_f, offset, strict=False)])
        if parts_f
        else np.zeros((0, 3), dtype=np.int64)
    )
    return Tree(
        id=tree_id,
        base_xyz=base_of(vertices, xyz, faces),
        apple_xyz=xyz,
        apple_radius_m=radius,
        wood_vertices=vertices,
        wood_faces=faces,
        form="loaded",
    )
