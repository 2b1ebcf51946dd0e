from pathlib import Path

import numpy as np
import pytest
import trimesh

from orchard.catalog import catalog_names
from orchard.errors import InputError
from orchard.world import list_worlds, load_world

EXPECTED = {
    "demo",
    "tall-spindle-block",
    "fruiting-wall-block",
    "paper-tree",
    "tall-spindle-tree",
    "fruiting-wall-tree",
    "wide-tree",
}


def test_catalog_lists_every_world_with_a_description() -> None:
    listed = dict(list_worlds())
    assert set(listed) >= EXPECTED
    assert set(listed) == set(catalog_names("worlds"))
    assert all(desc and "\n" not in desc for desc in listed.values())


@pytest.mark.parametrize("name", sorted(EXPECTED - {"tall-spindle-block", "fruiting-wall-block"}))
def test_small_catalog_worlds_load(name: str) -> None:
    world = load_world(name)
    assert world.name == name and world.n_apples > 0 and world.source.endswith(f"{name}.toml")


def test_block_worlds_load() -> None:
    block = load_world("tall-spindle-block")
    assert len(block.rows) == 10 and len(block.trees) == 300 - 5
    assert (block.row_spacing_m, block.tree_spacing_m) == (3.5, 1.0)
    wall = load_world("fruiting-wall-block")
    assert len(wall.rows) == 6 and all(t.form == "fruiting-wall" for t in wall.trees)


def test_demo_and_paper_tree_shapes() -> None:
    demo = load_world("demo")
    assert len(demo.rows) == 2 and len(demo.trees) == 6
    paper = load_world("paper-tree")
    assert paper.rows == () and paper.n_apples == 349


def write(tmp_path: Path, text: str, name: str = "w.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


ORCHARD = """
seed = 1
[orchard]
rows = 1
trees_per_row = 2
row_spacing_m = 3.5
tree_spacing_m = 1.0
form = "tall-spindle"
"""


def test_load_by_path_and_defaults(tmp_path: Path) -> None:
    world = load_world(write(tmp_path, ORCHARD, "mine.toml"))
    assert world.name == "mine" and world.headland_m == 5.0 and len(world.trees) == 2


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("rows = [1,", "malformed TOML"),
        (ORCHARD + "colour = 'red'\n", "unknown key\\(s\\) 'colour' in \\[orchard\\]"),
        ("flavour = 1\n" + ORCHARD, "unknown key\\(s\\) 'flavour' in the top level"),
        (ORCHARD.replace("rows = 1", "rows = 'two'"), "rows must be an integer, got 'two'"),
        (ORCHARD.replace("rows = 1", "rows = -3"), "rows must be a positive integer, got -3"),
        (ORCHARD.replace("rows = 1", "rows = true"), "rows must be an integer, got True"),
        (ORCHARD.replace("tall-spindle", "palm"), "unknown tree form 'palm'"),
        (ORCHARD.replace("seed = 1", "seed = -1"), "seed must be a non-negative integer, got -1"),
        (ORCHARD.replace("rows = 1\n", ""), "lacks required key\\(s\\) rows"),
        (ORCHARD.replace("3.5", "'wide'"), "row_spacing_m must be a number, got 'wide'"),
        ("[orchard]\nrows = 1\n[orchard.x]\n", "unknown key"),
        ("orchard = 3\n", "orchard must be a table, got 3"),
        (ORCHARD + "missing = [[0, 9]]\n", "missing entries"),
        (ORCHARD + "origin = [1]\n", "origin must be two numbers"),
        ("seed = 0\n", "exactly one \\[orchard\\] or \\[tree\\]"),
        ("[tree]\npreset = 'paper-tree'\n" + ORCHARD, "exactly one \\[orchard\\] or \\[tree\\]"),
        ("[tree]\npreset = 'oak'\n", "unknown preset 'oak'"),
        ("[tree]\nform = 'wide'\npreset = 'paper-tree'\n", "exactly one of preset, form"),
        ("[tree]\nform = 'wide'\nunits = 'cm'\n", "units applies to files only"),
        ("[tree]\nform = 'wide'\nn_apples = 'many'\n", "n_apples must be an integer, got 'many'"),
        ("[tree]\nform = 'wide'\nheight = 3\n", "unknown key\\(s\\) 'height' in \\[tree\\]"),
        ("[tree]\napples_csv = 'nope.csv'\n", "apples_csv file not found: .*nope.csv"),
        ("name = 5\n[tree]\nform = 'wide'\n", "name must be a string, got 5"),
    ],
)
def test_bad_world_files_name_the_file(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path, text, "broken.toml")
    with pytest.raises(InputError, match=message) as info:
        load_world(path)
    assert str(info.value).startswith(str(path))


def test_unknown_catalog_name_lists_the_catalog() -> None:
    with pytest.raises(InputError, match="no world named 'atlantis'.*demo"):
        load_world("atlantis")


def test_tree_from_relative_files(tmp_path: Path) -> None:
    data = tmp_path / "data"
    data.mkdir()
    (data / "apples.csv").write_text("x,y,z,d\n10,0,150,7.5\n-10,5,160,8\n")
    trunk = trimesh.creation.cylinder(radius=5.0, height=200.0)
    trunk.apply_translation([0, 0, 100.0])
    trunk.export(data / "trunk.stl")
    text = (
        'name = "scan"\n[tree]\nid = "t9"\napples_csv = "data/apples.csv"\n'
        'wood_mesh = "data/trunk.stl"\nunits = "cm"\n'
    )
    world = load_world(write(tmp_path, text))
    tree = world.tree("t9")
    assert tree.n_apples == 2 and np.allclose(tree.apple_radius_m, [0.0375, 0.04])
    assert tree.has_mesh and np.ptp(tree.wood_vertices[:, 2]) == pytest.approx(2.0)


def test_errors_inside_data_files_are_prefixed_by_the_world_file(tmp_path: Path) -> None:
    (tmp_path / "apples.csv").write_text("x,y,z\n1,2,oops\n")
    path = write(tmp_path, '[tree]\napples_csv = "apples.csv"\n')
    with pytest.raises(InputError, match="apples.csv: line 2: not a number: 'oops'") as info:
        load_world(path)
    assert str(info.value).startswith(str(path))


def test_a_tree_file_may_name_its_ground(tmp_path: Path) -> None:
    (tmp_path / "a.csv").write_text("x,y,z\n0.1,0,101.5\n-0.1,0,101.6\n", encoding="utf-8")
    toml = tmp_path / "w.toml"
    toml.write_text('[tree]\napples_csv = "a.csv"\nground_z = 100\n', encoding="utf-8")
    tree = load_world(str(toml)).trees[0]
    assert np.allclose(tree.apple_xyz[:, 2], [1.5, 1.6])
    toml.write_text('[tree]\nform = "wide"\nground_z = 1.0\n', encoding="utf-8")
    with pytest.raises(InputError, match="ground_z applies to files only"):
        load_world(str(toml))
    toml.write_text('[tree]\napples_csv = "a.csv"\nground_z = "low"\n', encoding="utf-8")
    with pytest.raises(InputError, match="ground_z must be a number"):
        load_world(str(toml))


@pytest.mark.parametrize("tree_id", ["a b/c", "../../outside", ".hidden", "", "x" * 65, "t\n1"])
def test_tree_ids_that_are_not_plain_names_are_refused(tmp_path: Path, tree_id: str) -> None:
    """Ids name the tree store's files: a path in an id would write outside the plan
    folder."""
    path = tmp_path / "w.toml"
    escaped = tree_id.replace("\n", "\\n")
    path.write_text(f'[tree]\npreset = "paper-tree"\nid = "{escaped}"\n', encoding="utf-8")
    with pytest.raises(InputError, match="id .* must be 1-64 letters") as err:
        load_world(str(path))
    assert "w.toml" in str(err.value)


@pytest.mark.parametrize("name", ["../../escaped", "a/b", "", ".hidden", "x" * 101])
def test_world_names_that_would_steer_the_output_folder_are_refused(
    tmp_path: Path, name: str
) -> None:
    """The default output folder is out/<name>: a path in a name would write elsewhere."""
    path = tmp_path / "w.toml"
    path.write_text(f'name = "{name}"\n[tree]\npreset = "paper-tree"\n', encoding="utf-8")
    with pytest.raises(InputError, match="name .* must be 1-100 characters") as err:
        load_world(str(path))
    assert "w.toml" in str(err.value)


def test_a_world_with_nothing_to_pick_is_refused_naming_its_file(tmp_path: Path) -> None:
    block = (
        "[orchard]\nrows = 1\ntrees_per_row = 2\nrow_spacing_m = 3.5\ntree_spacing_m = 1.0\n"
        'form = "tall-spindle"\n'
    )
    empty = tmp_path / "empty.toml"
    empty.write_text(block + "missing = [[0, 0], [0, 1]]\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"empty.toml: the world has no trees"):
        load_world(str(empty))
    bare = tmp_path / "bare.toml"
    bare.write_text('[tree]\nform = "wide"\nn_apples = 0\n', encoding="utf-8")
    with pytest.raises(InputError, match=r"bare.toml: the world's 1 tree\(s\) hold no apples"):
        load_world(str(bare))
