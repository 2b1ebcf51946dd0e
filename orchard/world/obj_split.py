"""Split a whole tree model (OBJ) into apples and wood.

Every object/group of the file is cut into connected components (vertices
are merged first, so faces sharing a corner belong together). A component is
an apple when it is near-spherical and apple-sized:

- a least-squares sphere fitted to its vertices has a diameter inside
  ``apple_diameter_range_m``;
- at least 90 % of its vertices lie within 25 % of the radius from that
  sphere (tolerates dimples, a short stem, low-poly spheres);
- its bounding box is roughly cubic (shortest side >= 0.6 x longest).

Everything else is wood. Apple centre and radius come from the fit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from orchard.errors import InputError
from orchard.world.meshes import triangle_meshes
from orchard.world.units import unit_factor

_MIN_VERTICES = 8


def fit_sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares sphere through points: centre and radius."""
    a = np.column_stack([2.0 * points, np.ones(len(points))])
    b = np.einsum("ij,ij->i", points, points)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = sol[:3]
    return centre, float(np.sqrt(max(sol[3] + centre @ centre, 0.0)))


def _apple_fit(
    vertices: np.ndarray, diameter_range_m: tuple[float, float]
) -> tuple[np.ndarray, float] | None:
    if len(vertices) < _MIN_VERTICES:
        return None
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    if extent.max() <= 0 or extent.min() < 0.6 * extent.max():
        return None
    centre, radius = fit_sphere(vertices)
    if not diameter_range_m[0] <= 2 * radius <= diameter_range_m[1]:
        return None
    dev = np.abs(np.linalg.norm(vertices - centre, axis=1) - radius)
    if np.mean(dev <= 0.25 * radius) < 0.9:
        return None
    return centre, radius


def _components(path: Path, factor: float) -> list[trimesh.Trimesh]:
    try:
        loaded = trimesh.load(path, file_type="obj", process=False, group_material=False)
    except Exception as exc:  # trimesh raises many kinds for corrupt files
        raise InputError(f"cannot read OBJ: {exc}", path) from None
    meshes = triangle_meshes(loaded)
    parts: list[trimesh.Trimesh] = []
    for mesh in meshes:
        if len(mesh.faces) == 0:
            continue
        mesh = trimesh.Trimesh(np.asarray(mesh.vertices) * factor, mesh.faces, process=False)
        mesh.merge_vertices(merge_tex=True, merge_norm=True)
        parts += list(mesh.split(only_watertight=False))
    if not parts:
        raise InputError("OBJ holds no triangles", path)
    return parts


def split_apple_obj(
    path: str | Path,
    *,
    units: str = "m",
    apple_diameter_range_m: tuple[float, float] = (0.05, 0.11),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Apple centres (n, 3), radii (n,), wood vertices and faces (metres) from one OBJ."""
    path = Path(path)
    factor = unit_factor(units, path)
    lo, hi = (float(v) for v in apple_diameter_range_m)
    if not 0 < lo < hi:
        raise InputError(f"apple_diameter_range_m must be 0 < low < high, got {(lo, hi)!r}", path)
    if not path.is_file():
        raise InputError("file not found", path)
    if path.suffix.lower() != ".obj":
        raise InputError(
            f"whole_obj must be an OBJ file (apples and wood as its parts), got {path.suffix!r}",
            path,
        )
    centres: list[np.ndarray] = []
    radii: list[float] = []
    wood: list[trimesh.Trimesh] = []
    for part in _components(path, factor):
        fit = _apple_fit(np.asarray(part.vertices), (lo, hi))
        if fit is None:
            wood.append(part)
        else:
            centres.append(fit[0])
            radii.append(fit[1])
    if not centres:
        raise InputError(
            f"no apple-sized spherical parts found (diameters {lo:g}-{hi:g} m after units "
            f"{units!r})",
            path,
        )
    if wood:
        merged = trimesh.util.concatenate(wood) if len(wood) > 1 else wood[0]
        assert isinstance(merged, trimesh.Trimesh)
        wood_v = np.asarray(merged.vertices, dtype=np.float64)
        wood_f = np.asarray(merged.faces, dtype=np.int64)
    else:
        wood_v, wood_f = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.asarray(centres), np.asarray(radii), wood_v, wood_f
