"""scene.glb: loads back with trimesh and holds every part of the plan."""

from __future__ import annotations

import numpy as np
import trimesh

from orchard.report.scene import sphere_template, write_scene_glb


def test_scene_loads_back_with_all_geometry(demo, tmp_path):
    plan, mesh = demo
    path = write_scene_glb(plan, mesh, tmp_path / "scene.glb")
    scene = trimesh.load(path)
    assert isinstance(scene, trimesh.Scene)
    geoms = scene.geometry
    assert len(geoms["wood"].faces) == len(mesh.faces)
    assert np.allclose(geoms["wood"].bounds, mesh.bounds, atol=1e-5)
    ball = sphere_template(len(plan["apples"]))
    apples = sum(len(g.vertices) for name, g in geoms.items() if name.startswith("apples_"))
    lost = len(plan["unreachable"])
    assert apples == (len(plan["apples"]) - lost) * len(ball.vertices)
    assert len(geoms["unreachable_apples"].vertices) == lost * len(ball.vertices)
    assert len(geoms["zone_centres"].vertices) == len(plan["zones"]) * len(ball.vertices)
    routes = sorted(name for name in geoms if name.startswith("route_"))
    assert routes == sorted(f"route_{r['id']}" for r in plan["robots"])
    for r in plan["robots"]:
        line = geoms[f"route_{r['id']}"]
        ends = line.vertices[[0, -1]]
        assert np.allclose(ends[0], r["depot"], atol=1e-5)
        assert np.allclose(ends[1], r["route"][-1]["move"]["path"][-1], atol=1e-5)


def test_scene_bytes_repeat(demo, tmp_path):
    plan, mesh = demo
    a = write_scene_glb(plan, mesh, tmp_path / "a.glb").read_bytes()
    b = write_scene_glb(plan, mesh, tmp_path / "b.glb").read_bytes()
    assert a == b


def test_many_apples_use_fewer_faces():
    assert len(sphere_template(100).faces) == 20
    assert len(sphere_template(50_000).faces) == 8
    octa = sphere_template(50_000)
    assert octa.is_watertight and np.allclose(np.linalg.norm(octa.vertices, axis=1), 1.0)
