"""Implausible apple files are refused with the value quoted: radii, duplicates, extents,
decimal commas."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.world import load_apples_csv, tree_from_files


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "apples.csv"
    path.write_text(text)
    return path


def test_fourth_column_of_ids_is_not_read_as_radii(tmp_path: Path) -> None:
    rows = [f"{0.1 * i:.1f}, 0.0, 1.5, {i}" for i in range(1, 26)]
    with pytest.raises(InputError) as err:
        load_apples_csv(write(tmp_path, "\n".join(rows) + "\n"))
    assert "apples.csv" in str(err.value) and "line 1" in str(err.value)
    assert "radius 1 m" in str(err.value)


@pytest.mark.parametrize(
    ("text", "units", "quoted"),
    [
        ("x,y,z,r\n0,0,1.5,0.4\n", "m", "radius 0.4 m"),
        ("x,y,z,diameter\n0,0,150,0.5\n", "cm", "diameter 0.5 cm"),
        ("x,y,z,r\n0,0,1500,300\n", "mm", "radius 300 mm"),
    ],
)
def test_implausible_sizes_are_refused(tmp_path: Path, text: str, units: str, quoted: str) -> None:
    with pytest.raises(InputError, match=quoted):
        load_apples_csv(write(tmp_path, text), units=units)


def test_plausible_sizes_pass(tmp_path: Path) -> None:
    _, r = load_apples_csv(write(tmp_path, "x,y,z,d\n0,0,150,7\n10,0,150,2.5\n"), units="cm")
    np.testing.assert_allclose(r, [0.035, 0.0125])


def test_duplicate_apples_are_refused_naming_both_lines(tmp_path: Path) -> None:
    text = "x,y,z\n0,0,1.5\n0.1,0,1.5\n0,0,1.5\n0,0,1.5\n"
    with pytest.raises(InputError) as err:
        load_apples_csv(write(tmp_path, text))
    message = str(err.value)
    assert "line 4 repeats the apple of line 2 at (0, 0, 1.5)" in message
    assert "2 duplicate apple(s)" in message


def test_100k_apples_at_one_point_are_refused_at_once(tmp_path: Path) -> None:
    path = write(tmp_path, "x,y,z\n" + "0.2,-0.1,1.5\n" * 100_000)
    with pytest.raises(InputError, match="99999 duplicate apple"):
        tree_from_files("t0", apples_csv=path)


@pytest.mark.parametrize(
    ("rows", "quoted"),
    [
        ("0,0,1.5\n1000,1000,1001.5\n", "apples span 1000 m in z"),
        ("0,0,1.5\n20000,0,1.5\n", "apples span 20000 m in x"),
    ],
)
def test_apples_far_outside_any_orchard_are_refused(tmp_path: Path, rows: str, quoted: str) -> None:
    with pytest.raises(InputError, match=quoted):
        tree_from_files("t0", apples_csv=write(tmp_path, "x,y,z\n" + rows))


def test_a_long_row_is_fine(tmp_path: Path) -> None:
    tree = tree_from_files("t0", apples_csv=write(tmp_path, "x,y,z\n0,0,1.5\n800,0,2.5\n"))
    assert len(tree.apple_xyz) == 2


@pytest.mark.parametrize(
    "text",
    ["1,5;2,3;1,7\n", "x;y;z\n1,5;2,3;1,7\n", "1,5 2,3 1,7\n", "1,5\t2,3\t1,7\n"],
    ids=["semicolons", "semicolons with header", "spaces", "tabs"],
)
def test_decimal_commas_get_a_clear_message(tmp_path: Path, text: str) -> None:
    with pytest.raises(InputError, match="decimal point, not a decimal comma: '1,5"):
        load_apples_csv(write(tmp_path, text))


def test_comma_separated_points_are_not_decimal_commas(tmp_path: Path) -> None:
    xyz, _ = load_apples_csv(write(tmp_path, "1.5,2.5,1.0\n1, 2, 3\n"))
    np.testing.assert_allclose(xyz, [[1.5, 2.5, 1.0], [1, 2, 3]])


def _trunk(tmp_path: Path, ground_cm: float) -> Path:
    import trimesh

    trunk = trimesh.creation.cylinder(radius=5.0, height=200.0)
    trunk.apply_translation([0, 0, ground_cm + 100.0])
    path = tmp_path / "trunk.ply"
    trunk.export(path)
    return path


def test_z_given_as_an_elevation_is_refused_naming_the_lowest_wood(tmp_path: Path) -> None:
    """A digitised tree whose z is an elevation (ground 250 m above sea level): every
    apple would be out of the lift's reach; the message says why and how to fix it."""
    csv = write(tmp_path, "x,y,z\n10,0,25150\n-10,0,25160\n")
    wood = _trunk(tmp_path, 25000.0)
    with pytest.raises(InputError, match=r"251\.5 to 251\.6 m above the ground") as err:
        tree_from_files("t0", apples_csv=csv, wood_mesh=wood, units="cm")
    assert "lowest wood point is at z = 250 m" in str(err.value)
    assert "ground_z" in str(err.value) and str(csv) in str(err.value)


def test_ground_z_puts_the_ground_at_zero(tmp_path: Path) -> None:
    csv = write(tmp_path, "x,y,z\n10,0,25150\n-10,0,25160\n")
    tree = tree_from_files(
        "t0", apples_csv=csv, wood_mesh=_trunk(tmp_path, 25000.0), units="cm", ground_z=25000
    )
    assert np.allclose(tree.apple_xyz[:, 2], [1.5, 1.6])
    assert np.isclose(tree.wood_vertices[:, 2].min(), 0.0)
    assert np.isclose(tree.base_xyz[2], 0.0)
    with pytest.raises(InputError, match=r"ground_z \(--ground-z\) nan is not a plausible"):
        tree_from_files("t0", apples_csv=csv, ground_z=float("nan"))


def test_apples_under_the_ground_are_refused(tmp_path: Path) -> None:
    """A y-up file read as z-up puts half the crown under the ground."""
    csv = write(tmp_path, "x,y,z\n0,1.5,-0.8\n0,1.6,0.7\n0,2.0,-0.2\n")
    with pytest.raises(InputError, match=r"1 apple\(s\) lie below the ground .* -0\.8 m"):
        tree_from_files("t0", apples_csv=csv)


def test_a_small_tree_given_y_up_is_refused(tmp_path: Path) -> None:
    """A 1 m tree scanned y-up: its apples lie about its trunk's axis, up to 0.4 m under
    z = 0 (found by fuzzing; 0.5 m of scan noise under the ground let it through)."""
    rows = "".join(f"{0.1 * i:.1f},{0.6 + 0.01 * i:.2f},{-0.4 + 0.03 * i:.2f}\n" for i in range(25))
    with pytest.raises(InputError, match=r"lie below the ground .* \(is the file y-up"):
        tree_from_files("t0", apples_csv=write(tmp_path, rows))
