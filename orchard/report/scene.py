"""The whole plan as one glTF scene (``scene.glb``) for any 3D viewer.

Nodes: ``wood`` (the obstacle mesh, or display capsules built from the world: see
:mod:`orchard.report.wood`), ``apples_<k>`` (apples of palette colour
``k``, zones coloured as in the tree pictures), ``unreachable_apples``,
``zone_centres``, ``depots`` and one line set ``route_<robot id>`` per robot.
Apples are low-poly spheres merged into one mesh per colour, so even a block of
~45k apples stays a handful of draw calls. Plain materials carry the colours
(no per-vertex colours: smaller files).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from trimesh.visual.material import PBRMaterial
from trimesh.visual.texture import TextureVisuals

from orchard.errors import InputError
from orchard.report.draw_data import PlanIndex, index_plan
from orchard.report.style import WOOD_RGBA, robot_colours, zone_colours
from orchard.report.wood import Wood, as_wood

APPLE_RADIUS_M = 0.04  # plan.json has no apple sizes; a typical apple
CENTRE_RADIUS_M = 0.06
DEPOT_SIZE_M = 0.4
FINE_APPLES_MAX = 10000  # up to this many apples: icospheres (20 faces), else octahedra (8)


def _material(rgba: Any, name: str) -> TextureVisuals:
    colour = (np.clip(np.asarray(rgba, dtype=np.float64), 0, 1) * 255).round().astype(np.uint8)
    material = PBRMaterial(
        name=name, baseColorFactor=colour, metallicFactor=0.0, roughnessFactor=0.8
    )
    return TextureVisuals(material=material)


def sphere_template(n_points: int) -> trimesh.Trimesh:
    """The low-poly sphere used for ``n_points`` markers (finer for fewer points)."""
    if n_points <= FINE_APPLES_MAX:
        return trimesh.creation.icosphere(subdivisions=0)
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array(
        [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    )
    return trimesh.Trimesh(v, f, process=False)


def _spheres(centres: np.ndarray, radius: float, template: trimesh.Trimesh) -> trimesh.Trimesh:
    tv = np.asarray(template.vertices, dtype=np.float64) * radius
    tf = np.asarray(template.faces, dtype=np.int64)
    v = (centres[:, None, :] + tv[None, :, :]).reshape(-1, 3)
    f = (tf[None, :, :] + (np.arange(len(centres)) * len(tv))[:, None, None]).reshape(-1, 3)
    return trimesh.Trimesh(v, f, process=False)


def _add(scene: trimesh.Scene, geom: Any, name: str, rgba: Any) -> None:
    if isinstance(geom, trimesh.Trimesh):
        if len(geom.faces) == 0:
            return
        geom.visual = _material(rgba, name)
    scene.add_geometry(geom, geom_name=name, node_name=name)


def _routes(scene: trimesh.Scene, index: PlanIndex) -> None:
    colours = robot_colours(max(len(index.robots), 1))
    for k, robot in enumerate(index.robots):
        pts = np.vstack([robot.depot[None, :]] + [s.path for s in robot.steps if len(s.path)])
        if len(pts) < 2:
            continue
        keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9]
        pts = pts[keep]
        if len(pts) < 2:
            continue
        line = trimesh.load_path(pts)
        line.colors = np.tile(
            (np.asarray(colours[k]) * 255).astype(np.uint8), (len(line.entities), 1)
        )
        scene.add_geometry(line, geom_name=f"route_{robot.id}", node_name=f"route_{robot.id}")


def build_scene(
    plan: Mapping[str, Any],
    obstacles: Wood | trimesh.Trimesh,
    *,
    index: PlanIndex | None = None,
) -> trimesh.Scene:
    """The plan's scene: wood, apples by zone colour, zone centres, depots, routes."""
    index = index if index is not None else index_plan(plan)
    scene = trimesh.Scene()
    verts, faces = as_wood(obstacles).display_mesh()
    _add(scene, trimesh.Trimesh(verts, faces, process=False), "wood", WOOD_RGBA)
    template = sphere_template(len(index.apple_xyz))
    palette = zone_colours()
    picked = index.apple_zone >= 0
    colour_of = np.full(len(index.apple_zone), -1)
    colour_of[picked] = index.zone_rank[index.apple_zone[picked]] % len(palette)  # none: no zones
    for k in range(len(palette)):
        members = np.flatnonzero(colour_of == k)
        if len(members):
            _add(
                scene,
                _spheres(index.apple_xyz[members], APPLE_RADIUS_M, template),
                f"apples_{k}",
                palette[k],
            )
    lost = index.apple_xyz[~picked]
    _add(scene, _spheres(lost, APPLE_RADIUS_M, template), "unreachable_apples", (0, 0, 0, 1))
    _add(
        scene,
        _spheres(index.zone_center, CENTRE_RADIUS_M, template),
        "zone_centres",
        (0.95, 0.95, 0.95, 1.0),
    )
    if index.robots:
        box = trimesh.creation.box(extents=(DEPOT_SIZE_M,) * 3)
        depots = np.array([r.depot for r in index.robots])
        _add(scene, _spheres(depots, 1.0, box), "depots", (0.1, 0.1, 0.1, 1.0))
    _routes(scene, index)
    return scene


def write_scene_glb(
    plan: Mapping[str, Any],
    obstacles: Wood | trimesh.Trimesh,
    path: str | Path,
    *,
    index: PlanIndex | None = None,
) -> Path:
    """Write :func:`build_scene` as binary glTF to ``path``."""
    path = Path(path)
    data = build_scene(plan, obstacles, index=index).export(file_type="glb")
    assert isinstance(data, bytes)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    except OSError as exc:
        raise InputError(f"cannot write scene: {exc.strerror}", path) from None
    return path
