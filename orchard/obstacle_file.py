"""The obstacle file's layout: one binary PLY whose header lists its per-tree pieces.

``orchard plan`` writes the wood as binary little-endian PLY (``float x, y, z`` per
vertex, or ``double`` where float32 would move a vertex by more than
:data:`FLOAT32_ERROR_M`, i.e. beyond about 4 m from the origin: a digitised orchard
in map coordinates lies kilometres from it; ``list uchar int vertex_indices`` per
face: 12 or 24 and 13 bytes), tree after tree:
each tree's vertices are one run of the vertex list and its faces one run of the face
list, indexing only that run. The header says so in comment lines, which every PLY
reader skips::

    comment orchard-pieces 1
    comment piece 340 640 "t0"
    comment piece 340 640 "t1"

one ``piece`` line per tree, in file order: its vertex count, its face count and its
id (a JSON string). A piece is thus a slice of the file, the same triangles the whole
file holds, and can be read on its own by offset (:meth:`ObstacleLayout.read_piece`)
without loading the rest. A file with the same layout but no piece lines (written
before the pieces existed, or by trimesh) reads as one piece; any other file
(:func:`read_layout` returns None) is for a general mesh reader.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from orchard.errors import InputError

PIECES_COMMENT = "orchard-pieces 1"
VERTEX_DTYPES: dict[str, np.dtype[Any]] = {"float": np.dtype("<f4"), "double": np.dtype("<f8")}
FACE_DTYPE = np.dtype([("n", "u1"), ("v", "<i4", (3,))])  # packed: 13 bytes
#: The most float32 may move a vertex before the file is written in double precision:
#: a quarter of the validator's distance tolerance (``validate.arm.ARM_TOLERANCE_M``).
FLOAT32_ERROR_M = 2.5e-7
MAX_HEADER_BYTES = 64 * 1024 * 1024  # a piece line per tree: room for a million trees
MAX_INDEX = 2**31 - 1  # faces store int32 indices


def _vertex_props(kind: str) -> list[str]:
    return [f"property {kind} {axis}" for axis in "xyz"]


def vertex_kind(max_abs_m: float) -> str:
    """``"float"`` when float32 keeps every coordinate up to ``max_abs_m`` within
    :data:`FLOAT32_ERROR_M` (half a unit in the last place: ``|x| * 2**-24``), else
    ``"double"``."""
    return "float" if max_abs_m * 2.0**-24 <= FLOAT32_ERROR_M else "double"


_FACE_PROPS = (
    ["property list uchar int vertex_indices"],
    ["property list uchar uint vertex_indices"],
)


@dataclass(frozen=True, eq=False)
class ObstacleLayout:
    """Where each piece of a binary PLY obstacle file lies. Piece ``k`` holds vertices
    ``vertex_start[k]:vertex_start[k + 1]`` and faces ``face_start[k]:face_start[k + 1]``;
    ``names[k]`` is its tree id (``""`` for the one piece of a file without pieces)."""

    path: Path
    data_offset: int
    names: tuple[str, ...]
    vertex_start: np.ndarray
    face_start: np.ndarray
    has_pieces: bool
    vertex_dtype: np.dtype[Any] = VERTEX_DTYPES["float"]  # of each coordinate

    @property
    def vertex_bytes(self) -> int:
        return 3 * self.vertex_dtype.itemsize

    @property
    def n_pieces(self) -> int:
        return len(self.names)

    @property
    def n_vertices(self) -> int:
        return int(self.vertex_start[-1])

    @property
    def n_faces(self) -> int:
        return int(self.face_start[-1])

    def whole(self) -> ObstacleLayout:
        """The same file as one piece."""
        return ObstacleLayout(
            self.path,
            self.data_offset,
            ("",),
            self.vertex_start[[0, -1]],
            self.face_start[[0, -1]],
            False,
            self.vertex_dtype,
        )

    def open(self) -> BinaryIO:
        try:
            return self.path.open("rb")
        except OSError as exc:
            raise InputError(f"cannot read obstacle mesh: {exc.strerror}", self.path) from None

    def read_vertices(self, k: int, handle: BinaryIO) -> np.ndarray:
        """Piece ``k``'s vertices ``(n, 3)`` as float64 (the file's values)."""
        v0, v1 = int(self.vertex_start[k]), int(self.vertex_start[k + 1])
        size = self.vertex_bytes
        raw = self._read(handle, self.data_offset + size * v0, size * (v1 - v0))
        v = np.frombuffer(raw, dtype=self.vertex_dtype).reshape(-1, 3).astype(np.float64)
        if not np.all(np.isfinite(v)):  # a NaN vertex would drop its faces from every check
            raise InputError(f"{self._what(k)} has non-finite vertex coordinates", self.path)
        return v

    def read_faces(self, k: int, handle: BinaryIO) -> np.ndarray:
        """Piece ``k``'s faces ``(m, 3)``, indexing its own vertices (0-based in the piece);
        :class:`InputError` when a face is not a triangle or leaves the piece."""
        v0, v1 = int(self.vertex_start[k]), int(self.vertex_start[k + 1])
        f0, f1 = int(self.face_start[k]), int(self.face_start[k + 1])
        offset = self.data_offset + self.vertex_bytes * self.n_vertices + FACE_DTYPE.itemsize * f0
        raw = self._read(handle, offset, FACE_DTYPE.itemsize * (f1 - f0))
        rec = np.frombuffer(raw, dtype=FACE_DTYPE)
        if np.any(rec["n"] != 3):
            raise InputError(f"{self._what(k)} has faces that are not triangles", self.path)
        faces = rec["v"].astype(np.int64) - v0
        if len(faces) and (faces.min() < 0 or faces.max() >= v1 - v0):
            raise InputError(f"{self._what(k)} has faces indexing vertices outside it", self.path)
        return faces

    def read_piece(self, k: int, handle: BinaryIO) -> tuple[np.ndarray, np.ndarray]:
        """Piece ``k``: ``(vertices float64 (n, 3), faces int64 (m, 3))``, faces local."""
        return self.read_vertices(k, handle), self.read_faces(k, handle)

    def _what(self, k: int) -> str:
        return f"piece {self.names[k]!r}" if self.has_pieces else "the mesh"

    def _read(self, handle: BinaryIO, offset: int, size: int) -> bytes:
        handle.seek(offset)
        raw = handle.read(size)
        if len(raw) != size:
            raise InputError("obstacle mesh is truncated", self.path)
        return raw


def _header_lines(path: Path, handle: BinaryIO) -> tuple[list[str], int] | None:
    first = handle.read(4)
    if first != b"ply\n":
        return None
    lines: list[str] = []
    size = 4
    while True:
        raw = handle.readline(MAX_HEADER_BYTES)
        size += len(raw)
        if not raw.endswith(b"\n") or size > MAX_HEADER_BYTES:
            return None
        try:
            line = raw.decode("ascii").rstrip("\r\n")
        except UnicodeDecodeError:
            return None
        if line == "end_header":
            return lines, size
        lines.append(line)


def _parse_pieces(path: Path, comments: list[str]) -> list[tuple[str, int, int]] | None:
    if PIECES_COMMENT not in comments:
        return None
    pieces = []
    for text in comments:
        if not text.startswith("piece "):
            continue
        parts = text.split(" ", 3)
        try:
            nv, nf, name = int(parts[1]), int(parts[2]), json.loads(parts[3])
        except (IndexError, ValueError):
            raise InputError(f"bad piece line in the header: {text[:60]!r}", path) from None
        if nv < 0 or nf < 0 or not isinstance(name, str):
            raise InputError(f"bad piece line in the header: {text[:60]!r}", path)
        pieces.append((name, nv, nf))
    return pieces


def read_layout(path: str | Path) -> ObstacleLayout | None:
    """The layout of a binary PLY obstacle file of orchard's kind (with or without piece
    lines), or None for any other file (ASCII PLY, other properties, GLB...).
    :class:`InputError` when the file cannot be read, its piece lines do not add up to
    its vertex and face counts, or it is shorter than its header says."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            header = _header_lines(path, handle)
            size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"cannot read obstacle mesh: {exc.strerror}", path) from None
    if header is None:
        return None
    lines, data_offset = header
    comments = [ln[len("comment ") :] for ln in lines if ln.startswith("comment ")]
    body = [ln for ln in lines if not ln.startswith(("comment ", "obj_info "))]
    if len(body) != 7 or body[0] != "format binary_little_endian 1.0":
        return None
    v_el, f_el = body[1].split(), body[5].split()
    if v_el[:2] != ["element", "vertex"] or f_el[:2] != ["element", "face"] or len(v_el) != 3:
        return None
    kinds = [k for k in VERTEX_DTYPES if body[2:5] == _vertex_props(k)]
    if not kinds or body[6:7] not in _FACE_PROPS or len(f_el) != 3:
        return None
    vertex_dtype = VERTEX_DTYPES[kinds[0]]
    try:
        n_vertices, n_faces = int(v_el[2]), int(f_el[2])
    except ValueError:
        return None
    if n_vertices < 0 or n_faces < 0:
        return None
    need = data_offset + 3 * vertex_dtype.itemsize * n_vertices + FACE_DTYPE.itemsize * n_faces
    if size < need:
        raise InputError(f"obstacle mesh is truncated ({size} of {need} bytes)", path)
    pieces = _parse_pieces(path, comments)
    names: tuple[str, ...] = ("",)
    if pieces is None:
        nv, nf = [n_vertices], [n_faces]
    else:
        names = tuple(p[0] for p in pieces)
        nv, nf = [p[1] for p in pieces], [p[2] for p in pieces]
        if sum(nv) != n_vertices or sum(nf) != n_faces:
            raise InputError(
                f"the header's pieces hold {sum(nv)} vertices and {sum(nf)} faces, "
                f"the file {n_vertices} and {n_faces}",
                path,
            )
    return ObstacleLayout(
        path,
        data_offset,
        names,
        np.concatenate([[0], np.cumsum(nv, dtype=np.int64)]),
        np.concatenate([[0], np.cumsum(nf, dtype=np.int64)]),
        pieces is not None,
        vertex_dtype,
    )


def write_pieces(
    path: str | Path,
    names: Sequence[str],
    counts: Sequence[tuple[int, int]],
    piece: Callable[[int], tuple[np.ndarray, np.ndarray]],
    kind: str = "float",
) -> Path:
    """Write a binary PLY of pieces: ``counts[k] = (vertices, faces)`` of piece ``k`` and
    ``piece(k) -> (vertices (n, 3), faces (m, 3) local to the piece)``, called once per
    piece in order, so only one piece is in memory at a time. ``kind``: the vertices'
    precision, ``"float"`` or ``"double"`` (see :func:`vertex_kind`)."""
    vertex_dtype = VERTEX_DTYPES[kind]
    vertex_bytes = 3 * vertex_dtype.itemsize
    path = Path(path)
    nv = np.array([c[0] for c in counts], dtype=np.int64).reshape(-1)
    nf = np.array([c[1] for c in counts], dtype=np.int64).reshape(-1)
    n_vertices, n_faces = int(nv.sum()), int(nf.sum())
    if n_vertices > MAX_INDEX:
        raise InputError(f"obstacle mesh has {n_vertices} vertices, PLY indices allow 2^31", path)
    lines = ["ply", "format binary_little_endian 1.0", f"comment {PIECES_COMMENT}"]
    lines += [
        f"comment piece {a} {b} {json.dumps(str(n))}" for n, a, b in zip(names, nv, nf, strict=True)
    ]
    lines += [f"element vertex {n_vertices}", *_vertex_props(kind), f"element face {n_faces}"]
    lines += [_FACE_PROPS[0][0], "end_header"]
    header = ("\n".join(lines) + "\n").encode("ascii")
    v_at = len(header)
    f_at = v_at + vertex_bytes * n_vertices
    with path.open("wb") as out:
        out.write(header)
        v0 = f0 = 0
        for k in range(len(nv)):
            verts, faces = piece(k)
            verts = np.asarray(verts, dtype=np.float64).reshape(-1, 3)
            faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
            if len(verts) != nv[k] or len(faces) != nf[k]:
                raise ValueError(f"piece {k} has {len(verts)}/{len(faces)}, not {nv[k]}/{nf[k]}")
            rec = np.empty(len(faces), dtype=FACE_DTYPE)
            rec["n"] = 3
            rec["v"] = faces + v0
            out.seek(v_at + vertex_bytes * v0)
            out.write(verts.astype(vertex_dtype).tobytes())
            out.seek(f_at + FACE_DTYPE.itemsize * f0)
            out.write(rec.tobytes())
            v0 += len(verts)
            f0 += len(faces)
        out.truncate(f_at + FACE_DTYPE.itemsize * n_faces)
    return path
