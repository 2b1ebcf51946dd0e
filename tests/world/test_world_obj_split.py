from pathlib import Path

import numpy as np
import pytest
import trimesh

from orchard.errors import InputError
from orchard.world import split_apple_obj, tree_from_files

APPLES = np.array([[0.3, 0.0, 1.5], [-0.3, 0.1, 1.2], [0.0, 0.4, 2.0], [0.2, -0.3, 1.8]])
RADII = np.array([0.04, 0.035, 0.045, 0.038])


def tree_parts() -> list[trimesh.Trimesh]:
    parts = []
    for c, r in zip(APPLES, RADII, strict=True):
        s = trimesh.creation.icosphere(subdivisions=2, radius=r)
        s.apply_translation(c)
        parts.append(s)
    trunk = trimesh.creation.cylinder(radius=0.06, height=2.5)
    trunk.apply_translation([0, 0, 1.25])
    branch = trimesh.creation.capsule(height=0.6, radius=0.02)
    branch.apply_translation([0.25, 0.0, 1.7])
    tiny_ball = trimesh.creation.icosphere(subdivisions=1, radius=0.01)  # too small: a knot
    tiny_ball.apply_translation([0.0, 0.0, 2.6])
    return parts + [trunk, branch, tiny_ball]


def wood_faces() -> int:
    return sum(len(p.faces) for p in tree_parts()[len(APPLES) :])


def test_objects_per_part(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    for k, mesh in enumerate(tree_parts()):
        scene.add_geometry(mesh, geom_name=f"part{k}")
    path = tmp_path / "tree.obj"
    scene.export(path)
    xyz, r, v, f = split_apple_obj(path)
    order = np.argsort(xyz[:, 2])
    assert len(xyz) == 4
    assert np.allclose(xyz[order], APPLES[np.argsort(APPLES[:, 2])], atol=1e-6)
    assert np.allclose(r[order], RADII[np.argsort(APPLES[:, 2])], rtol=0.03)
    assert len(f) == wood_faces()
    assert v[:, 2].max() > 2.4  # the trunk is wood


def test_one_object_split_by_connected_components_in_cm(tmp_path: Path) -> None:
    mesh = trimesh.util.concatenate(tree_parts())
    mesh.apply_scale(100.0)
    path = tmp_path / "tree_cm.obj"
    mesh.export(path)
    xyz, r, _, f = split_apple_obj(path, units="cm")
    assert len(xyz) == 4 and len(f) == wood_faces()
    assert np.allclose(np.sort(r), np.sort(RADII), rtol=0.03)
    tree = tree_from_files("t1", whole_obj=path, units="cm")
    assert tree.n_apples == 4 and len(tree.wood_faces) == wood_faces()
    # in metres the same parts are 100x too large to be apples
    with pytest.raises(InputError, match="no apple-sized"):
        split_apple_obj(path)


def test_obj_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="missing.obj: file not found"):
        split_apple_obj(tmp_path / "missing.obj")
    empty = tmp_path / "empty.obj"
    empty.write_text("# no faces\n")
    with pytest.raises(InputError, match="empty.obj"):
        split_apple_obj(empty)
