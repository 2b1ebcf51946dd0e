from pathlib import Path

import numpy as np
import pytest
import trimesh

from orchard.errors import InputError
from orchard.world import load_apples_csv, load_wood_mesh, tree_from_files


def write(tmp_path: Path, text: str, name: str = "apples.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_plain_xyz_in_metres_gets_default_radius(tmp_path: Path) -> None:
    xyz, r = load_apples_csv(write(tmp_path, "# scan 1\n0,0,1\n\n1.5, 2, 3\n"))
    assert np.array_equal(xyz, [[0, 0, 1], [1.5, 2, 3]])
    assert np.array_equal(r, [0.0375, 0.0375])


@pytest.mark.parametrize(
    ("units", "factor", "size"),
    [("cm", 0.01, 4.0), ("mm", 0.001, 40.0), ("ft", 0.3048, 0.125), ("in", 0.0254, 1.5)],
)
def test_units_apply_to_every_length(
    tmp_path: Path, units: str, factor: float, size: float
) -> None:
    text = f"x,y,z,radius\n100,200,300,{size}\n"
    xyz, r = load_apples_csv(write(tmp_path, text), units=units)
    assert np.allclose(xyz, [[100 * factor, 200 * factor, 300 * factor]])
    assert np.allclose(r, [size * factor])


def test_header_variants_order_and_diameter(tmp_path: Path) -> None:
    xyz, r = load_apples_csv(write(tmp_path, "Z; Diameter_cm; x; y\n150; 8; 10; 20\n"), units="cm")
    assert np.allclose(xyz, [[0.1, 0.2, 1.5]]) and np.allclose(r, [0.04])
    xyz, r = load_apples_csv(write(tmp_path, "x y z r\n1 2 3 0.04\n"))
    assert np.allclose(r, [0.04])
    _, r = load_apples_csv(write(tmp_path, "0,0,1,0.036\n"))
    assert np.allclose(r, [0.036])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "no apples"),
        ("# only a comment\nx,y,z\n", "no apples"),
        ("1,2\n", "line 1: expected 3 columns"),
        ("0,0,1\n1,2,3,4,5\n", "line 2: expected 3 columns, got 5"),
        ("0,0,1\n1,abc,3\n", "line 2: not a number: 'abc'"),
        ("0,0,1\n1,nan,3\n", "line 2: value must be finite"),
        ("x,y,z\n1,2,inf\n", "line 2: value must be finite"),
        ("x,y,z,r\n1,2,3,-0.04\n", "line 2: radius must be > 0"),
        ("x,y,height\n1,2,3\n", r"line 1: header lacks column\(s\) z"),
        ("x,y,z,size\n1,2,3,4\n", "line 1: column 'size': is it a radius or a diameter"),
        ("x,y\n1,2\n", "header lacks column"),
        ("x,y,z,r,d\n1,2,3,4,5\n", "more than one size column"),
    ],
)
def test_bad_csv_raises_input_error_naming_the_file(
    tmp_path: Path, text: str, message: str
) -> None:
    path = write(tmp_path, text, "bad_apples.csv")
    with pytest.raises(InputError, match=message) as info:
        load_apples_csv(path)
    assert "bad_apples.csv" in str(info.value)


def test_missing_file_and_unknown_unit(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="nowhere.csv: file not found"):
        load_apples_csv(tmp_path / "nowhere.csv")
    path = write(tmp_path, "0,0,1\n", "ok.csv")
    with pytest.raises(InputError, match="ok.csv: unknown unit 'yd'"):
        load_apples_csv(path, units="yd")


@pytest.mark.parametrize("ext", ["ply", "stl", "obj", "glb"])
def test_load_wood_mesh_formats(tmp_path: Path, ext: str) -> None:
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    path = tmp_path / f"wood.{ext}"
    box.export(path)
    v, f = load_wood_mesh(path)
    assert len(f) == 12
    assert np.allclose(np.ptp(v, axis=0), [1.0, 2.0, 3.0])
    v_cm, _ = load_wood_mesh(path, units="cm")
    assert np.allclose(np.ptp(v_cm, axis=0), [0.01, 0.02, 0.03])


def test_load_wood_mesh_flattens_scenes_with_transforms(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    scene.add_geometry(
        box, node_name="a", transform=trimesh.transformations.translation_matrix([5, 0, 0])
    )
    scene.add_geometry(
        box, node_name="b", transform=trimesh.transformations.translation_matrix([0, 0, 2])
    )
    path = tmp_path / "scene.glb"
    scene.export(path)
    v, f = load_wood_mesh(path)
    assert len(f) == 24
    assert np.allclose(v.min(axis=0), [-0.5, -0.5, -0.5]) and np.allclose(
        v.max(axis=0), [5.5, 0.5, 2.5]
    )


def test_load_wood_mesh_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="gone.ply: file not found"):
        load_wood_mesh(tmp_path / "gone.ply")
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"\x00\x01 not a mesh")
    with pytest.raises(InputError, match="junk.stl"):
        load_wood_mesh(junk)
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    with pytest.raises(InputError, match="empty.obj"):
        load_wood_mesh(empty)
    other = tmp_path / "wood.txt"
    other.write_text("x")
    with pytest.raises(InputError, match="unsupported mesh type"):
        load_wood_mesh(other)


def test_tree_from_files_combines_apples_and_wood(tmp_path: Path) -> None:
    csv = write(tmp_path, "x,y,z\n10,0,150\n-10,0,160\n")
    trunk = trimesh.creation.cylinder(radius=5.0, height=200.0)
    trunk.apply_translation([0, 0, 100.0])
    trunk.export(tmp_path / "trunk.ply")
    tree = tree_from_files("t3", apples_csv=csv, wood_mesh=tmp_path / "trunk.ply", units="cm")
    assert tree.id == "t3" and tree.form == "loaded" and tree.n_apples == 2
    assert np.allclose(tree.apple_xyz[0], [0.1, 0.0, 1.5])
    assert tree.has_mesh and len(tree.branch_p0) == 0
    assert np.allclose(tree.base_xyz, [0.0, 0.0, 0.0], atol=0.06)
    with pytest.raises(InputError, match="needs apples_csv or whole_obj"):
        tree_from_files("t0", wood_mesh=tmp_path / "trunk.ply")


def test_a_trunk_standing_on_its_scanned_ground_patch_has_its_base_at_the_trunk(
    tmp_path: Path,
) -> None:
    # a segmented scan's tree file holds its tile of ground, cut off-centre (2.0 m by
    # 1.2 m, the trunk 0.4 m from one edge), wavy by 3 cm; the base is the trunk's foot
    csv = write(tmp_path, "x,y,z\n0.3,0.1,1.5\n-0.2,0.2,1.8\n0.1,-0.3,2.2\n")
    trunk = trimesh.creation.cylinder(radius=0.06, height=2.0)
    trunk.apply_translation([0, 0, 1.0])
    gx, gy = np.meshgrid(np.linspace(-0.4, 1.6, 21), np.linspace(-0.3, 0.9, 13))
    gz = 0.03 * np.sin(3 * gx) * np.cos(4 * gy)
    ground = trimesh.Trimesh(
        np.column_stack([gx.ravel(), gy.ravel(), gz.ravel()]),
        [[i * 21 + j, i * 21 + j + 1, (i + 1) * 21 + j] for i in range(12) for j in range(20)],
        process=False,
    )
    trimesh.util.concatenate([trunk, ground]).export(tmp_path / "scan.ply")
    tree = tree_from_files("t0", apples_csv=csv, wood_mesh=tmp_path / "scan.ply")
    assert np.allclose(tree.base_xyz[:2], [0.0, 0.0], atol=0.03)
    assert -0.04 <= tree.base_xyz[2] <= 0.04  # on the ground beside the trunk
    # without the ground the base is where it always was: the trunk's lowest wood
    trunk.export(tmp_path / "trunk.ply")
    bare = tree_from_files("t0", apples_csv=csv, wood_mesh=tmp_path / "trunk.ply")
    assert np.allclose(bare.base_xyz, [0.0, 0.0, 0.0], atol=0.06)


def _lying_tree(tmp_path: Path) -> tuple[Path, Path]:
    """Apples of a 3 m tree (z up) and its trunk written y-up, as glTF tools write."""
    csv = write(tmp_path, "x,y,z\n0.3,0.1,1.5\n-0.2,0.2,2.4\n0.1,-0.3,3.0\n")
    trunk = trimesh.creation.cylinder(radius=0.08, height=3.0)
    trunk.apply_translation([0, 0, 1.5])
    wide = trimesh.creation.box([2.4, 0.1, 0.1])  # a scaffold branch at 1.8 m
    wide.apply_translation([0, 0, 1.8])
    mesh = trimesh.util.concatenate([trunk, wide])
    v = np.asarray(mesh.vertices)
    mesh.vertices = np.column_stack([v[:, 0], v[:, 2], -v[:, 1]])  # z-up (x, y, z) -> y-up
    mesh.export(tmp_path / "yup.glb")
    return csv, tmp_path / "yup.glb"


def test_wood_lying_on_its_side_is_refused_and_read_right_with_wood_up_y(tmp_path: Path) -> None:
    csv, glb = _lying_tree(tmp_path)
    with pytest.raises(InputError, match=r'lies on its side.*y-up.*wood_up = "y"'):
        tree_from_files("t0", apples_csv=csv, wood_mesh=glb)
    tree = tree_from_files("t0", apples_csv=csv, wood_mesh=glb, wood_up="y")
    assert tree.wood_vertices[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert tree.wood_vertices[:, 2].max() == pytest.approx(3.0, abs=1e-9)
    assert np.allclose(tree.base_xyz, [0.0, 0.0, 0.0], atol=0.06)
    with pytest.raises(InputError, match="unknown up axis 'x'"):
        load_wood_mesh(glb, up="x")


def test_wood_up_in_a_world_file(tmp_path: Path) -> None:
    from orchard.world import load_world

    csv, glb = _lying_tree(tmp_path)
    world = tmp_path / "w.toml"
    world.write_text(f'[tree]\napples_csv = "{csv.name}"\nwood_mesh = "yup.glb"\nwood_up = "y"\n')
    assert load_world(str(world)).trees[0].wood_vertices[:, 2].max() == pytest.approx(3.0)
    world.write_text('[tree]\nform = "wide"\nwood_up = "y"\n')
    with pytest.raises(InputError, match="wood_up applies to files only"):
        load_world(str(world))


def test_single_precision_map_coordinates_are_refused(tmp_path: Path) -> None:
    # a float32 export 5,000 km from the origin: its coordinates step by 0.5 m
    east, north = 512_348.0, 5_412_345.0
    csv = write(tmp_path, f"x,y,z\n{east + 0.3},{north + 0.1},1.5\n{east - 0.2},{north},2.1\n")
    trunk = trimesh.creation.cylinder(radius=0.08, height=2.0)
    trunk.apply_translation([east, north, 1.0])
    v32 = np.asarray(trunk.vertices).astype(np.float32).astype(np.float64)
    lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in v32]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in np.asarray(trunk.faces)]
    (tmp_path / "f32.obj").write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"single-precision \(float32\).* step by 0.5 m"):
        tree_from_files("t0", apples_csv=csv, wood_mesh=tmp_path / "f32.obj")
    trunk.export(tmp_path / "f64.obj")  # the same in double precision plans
    assert tree_from_files("t0", apples_csv=csv, wood_mesh=tmp_path / "f64.obj").has_mesh


def test_other_named_columns_are_skipped(tmp_path: Path) -> None:
    """Ids, labels and a point cloud's colours beside x, y, z are not read (r with g and
    b beside it is red, not a radius)."""
    path = tmp_path / "cloud.csv"
    path.write_text(
        "id;label;X;Y;Z;diameter_mm;r;g;b\n7;ripe;0.1;0;1.5;0.07;200;30;30\n"
        "8;green;0.3;0.1;1.6;0.08;90;200;40\n",
        encoding="utf-8",
    )
    xyz, radius = load_apples_csv(path)
    assert np.allclose(xyz, [[0.1, 0.0, 1.5], [0.3, 0.1, 1.6]])
    assert np.allclose(radius, [0.035, 0.04])
    colours = tmp_path / "rgb.csv"
    colours.write_text("x,y,z,r,g,b\n0.1,0,1.5,255,0,0\n", encoding="utf-8")
    _, radius = load_apples_csv(colours)
    assert np.allclose(radius, [0.0375])  # the default: no size column


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16", "cp1252", "latin-1"])
def test_csvs_from_spreadsheets_load_whatever_their_encoding(tmp_path: Path, encoding: str) -> None:
    """Excel's "Unicode text" is UTF-16 with a byte-order mark; older exports use a code
    page, whose header words (a degree sign, an umlaut) are not UTF-8."""
    text = "x;y;z;Höhe °;diameter\n0.1;0.2;1.5;x;0.070\n0.4;0.2;1.6;y;0.072\n"
    path = tmp_path / "apples.csv"
    path.write_bytes(text.encode(encoding))
    xyz, radius = load_apples_csv(path)
    assert np.allclose(xyz, [[0.1, 0.2, 1.5], [0.4, 0.2, 1.6]])
    assert np.allclose(radius, [0.035, 0.036])


def test_wood_in_another_place_than_its_apples_is_refused(tmp_path: Path) -> None:
    apples = tmp_path / "apples.csv"
    apples.write_text("x,y,z\n0,0,1.5\n0.3,0.1,1.8\n", encoding="utf-8")
    for shift, refused in ((1000.0, True), (3.0, False)):
        trunk = trimesh.creation.cylinder(radius=0.1, height=2.0)
        trunk.apply_translation([shift, 0.0, 1.0])
        wood = tmp_path / f"wood{shift:g}.ply"
        trunk.export(wood)
        if refused:
            with pytest.raises(InputError, match=r"wood1000.ply: the wood lies 999.* same frame"):
                tree_from_files("t0", apples_csv=apples, wood_mesh=wood)
        else:
            assert tree_from_files("t0", apples_csv=apples, wood_mesh=wood).has_mesh


def test_a_stray_point_of_a_scan_far_off_is_refused_naming_it(tmp_path: Path) -> None:
    """A scan in map coordinates with one triangle left at the origin (unset points)."""
    trunk = trimesh.creation.cylinder(radius=0.1, height=2.0)
    trunk.apply_translation([512_345.0, 5_412_345.0, 1.0])
    stray = trimesh.Trimesh([[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0]], [[0, 1, 2]])
    path = tmp_path / "scan.ply"
    trimesh.util.concatenate([trunk, stray]).export(path)
    with pytest.raises(InputError, match=r"scan.ply: the wood spans .* farthest point \(0, 0, 0\)"):
        load_wood_mesh(path)


def test_vertices_no_face_uses_are_dropped(tmp_path: Path) -> None:
    path = tmp_path / "wood.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1e30 0 0\nf 1 2 3\n", encoding="utf-8")
    v, f = load_wood_mesh(path)
    assert len(v) == 3 and f.tolist() == [[0, 1, 2]]


def test_an_obj_with_a_latin1_comment_is_read(tmp_path: Path) -> None:
    """Exporters write their own names and units into comments, in their code page."""
    path = tmp_path / "wood.obj"
    path.write_bytes("# Stamm, Höhe 3 m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode("latin-1"))
    v, f = load_wood_mesh(path)
    assert len(v) == 3 and len(f) == 1


def test_whole_obj_must_be_an_obj(tmp_path: Path) -> None:
    path = tmp_path / "tree.ply"
    trimesh.creation.icosphere().export(path)
    with pytest.raises(InputError, match=r"tree.ply: whole_obj must be an OBJ file"):
        tree_from_files("t0", whole_obj=path)


@pytest.mark.parametrize(
    "text",
    [
        'x,y,z,label\n0.1,0.2,1.5,"Gala, ripe"\n0.4,0.2,1.6,green\n',  # a quoted separator
        '"x","y","z"\n"0.1","0.2","1.5"\n"0.4","0.2","1.6"\n',  # every field quoted
        "x,y,z,seen\n0.1,0.2,1.5,2023-09-12 10:31:00\n0.4,0.2,1.6,2023-09-12 10:32:00\n",
        "x [m] y [m] z [m]\n0.1 0.2 1.5\n0.4 0.2 1.6\n",  # white space, units in brackets
        'x;y;z;label\n0.1;0.2;1.5;"a;b"\n0.4;0.2;1.6;c\n',
    ],
    ids=["quoted comma", "quoted numbers", "timestamp", "spaced units", "quoted semicolon"],
)
def test_csv_shapes_spreadsheets_and_scripts_write(tmp_path: Path, text: str) -> None:
    path = tmp_path / "apples.csv"
    path.write_text(text, encoding="utf-8")
    xyz, _ = load_apples_csv(path)
    assert np.allclose(xyz, [[0.1, 0.2, 1.5], [0.4, 0.2, 1.6]])


def test_a_mesh_too_fine_to_plan_is_refused_with_its_count(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import orchard.world.loaders as loaders

    monkeypatch.setattr(loaders, "MAX_WOOD_FACES", 100)
    path = tmp_path / "scan.ply"
    trimesh.creation.icosphere(subdivisions=3).export(path)  # 1,280 triangles
    with pytest.raises(InputError, match=r"scan.ply: the wood has 1,280 triangles.*simplify"):
        load_wood_mesh(path)


def test_wood_in_other_units_than_its_apples_is_refused(tmp_path: Path) -> None:
    """A 2.6 m tree's mesh written in metres, read with apples given in centimetres
    (one --units for both): the wood shrinks to 2.6 cm among apples spread over 2 m."""
    apples = tmp_path / "apples.csv"
    apples.write_text("x,y,z\n-60,10,80\n50,-20,150\n10,30,240\n", encoding="utf-8")
    trunk = trimesh.creation.cylinder(radius=0.08, height=2.6)
    trunk.apply_translation([0.0, 0.0, 1.3])
    trunk.export(tmp_path / "metres.ply")
    with pytest.raises(InputError, match=r"metres.ply: the wood spans 0.0261 m but its apples"):
        tree_from_files("t0", apples_csv=apples, wood_mesh=tmp_path / "metres.ply", units="cm")
    trunk.apply_scale(100.0)
    trunk.export(tmp_path / "centimetres.ply")
    tree = tree_from_files(
        "t0", apples_csv=apples, wood_mesh=tmp_path / "centimetres.ply", units="cm"
    )
    assert tree.wood_vertices[:, 2].max() == pytest.approx(2.6)
    # a short stub among the apples of a small tree is kept: the rule asks for a twentieth
    stub = trimesh.creation.cylinder(radius=0.05, height=0.3)
    stub.apply_translation([0.0, 0.0, 0.15])
    stub.export(tmp_path / "stub.ply")
    metres = tmp_path / "apples_m.csv"
    metres.write_text("x,y,z\n-0.6,0.1,0.8\n0.5,-0.2,1.5\n0.1,0.3,2.4\n", encoding="utf-8")
    assert (
        len(tree_from_files("t0", apples_csv=metres, wood_mesh=tmp_path / "stub.ply").apple_xyz)
        == 3
    )
