"""Aisle layout, drive paths and depots."""

from __future__ import annotations

import numpy as np
import pytest

from orchard.errors import InputError
from orchard.fleet import (
    AisleLayout,
    AislePoint,
    drive_length_matrix,
    drive_lengths,
    drive_path,
    headland_depots,
)
from orchard.fleet.layout import arm_face
from orchard.world.tree import Row, World

LAYOUT = AisleLayout(
    n_rows=4, row0_y_m=10.0, row_spacing_m=3.5, x_west_m=0.0, x_east_m=20.0, headland_m=6.0
)


def _random_points(rng: np.random.Generator, k: int) -> list[AislePoint]:
    aisles = rng.integers(0, LAYOUT.n_aisles, k)
    xs = rng.uniform(LAYOUT.west_x_m, LAYOUT.east_x_m, k)
    return [AislePoint(int(a), float(x)) for a, x in zip(aisles, xs, strict=True)]


def test_layout_geometry() -> None:
    assert LAYOUT.n_aisles == 5
    assert LAYOUT.aisle_y(0) == pytest.approx(8.25)
    assert LAYOUT.aisle_y(4) == pytest.approx(10.0 + 3.5 * 3.5)
    assert (LAYOUT.west_x_m, LAYOUT.east_x_m) == (-3.0, 23.0)
    assert LAYOUT.side_aisle(2, "south") == 2 and LAYOUT.side_aisle(2, "north") == 3


def test_same_aisle_is_straight() -> None:
    path, length = drive_path(LAYOUT, AislePoint(1, 2.0), AislePoint(1, 7.5))
    assert length == pytest.approx(5.5)
    np.testing.assert_allclose(path, [[2.0, 11.75], [7.5, 11.75]])


def test_cheaper_headland_is_taken() -> None:
    # West: 3 to the headland line, 4 back, 2 aisles * 3.5 across = 14; east is 52.
    path, length = drive_path(LAYOUT, AislePoint(0, 0.0), AislePoint(2, 1.0))
    assert length == pytest.approx(3.0 + 4.0 + 7.0)
    np.testing.assert_allclose(path[:, 0], [0.0, -3.0, -3.0, 1.0])
    path, length = drive_path(LAYOUT, AislePoint(3, 19.0), AislePoint(1, 20.0))
    assert length == pytest.approx(4.0 + 3.0 + 7.0)
    np.testing.assert_allclose(path[:, 0], [19.0, 23.0, 23.0, 20.0])


def test_zero_and_headland_end_drives() -> None:
    path, length = drive_path(LAYOUT, AislePoint(2, 5.0), AislePoint(2, 5.0))
    assert length == 0.0 and path.shape == (1, 2)
    path, length = drive_path(LAYOUT, AislePoint(0, -3.0), AislePoint(4, -3.0))
    assert length == pytest.approx(14.0) and len(path) == 2


def test_drive_paths_never_cross_a_row() -> None:
    rng = np.random.default_rng(3)
    aisle_ys = LAYOUT.aisle_y(np.arange(LAYOUT.n_aisles))
    points = _random_points(rng, 60)
    for a in points:
        for b in points[::7]:
            path, length = drive_path(LAYOUT, a, b)
            np.testing.assert_allclose(path[0], [a.x_m, float(LAYOUT.aisle_y(a.aisle))])
            np.testing.assert_allclose(path[-1], [b.x_m, float(LAYOUT.aisle_y(b.aisle))])
            for p, q in zip(path[:-1], path[1:], strict=True):
                if p[1] == q[1]:  # along an aisle centre line
                    assert np.isclose(aisle_ys, p[1]).any()
                else:  # across, only on a headland line beyond the rows
                    assert p[0] == q[0]
                    assert p[0] < LAYOUT.x_west_m or p[0] > LAYOUT.x_east_m
            seg = np.abs(np.diff(path, axis=0)).sum()
            assert length == pytest.approx(seg)


def test_lengths_agree_and_form_a_metric() -> None:
    rng = np.random.default_rng(4)
    points = _random_points(rng, 40)
    matrix = drive_length_matrix(LAYOUT, points)
    assert matrix.shape == (40, 40)
    np.testing.assert_allclose(matrix, matrix.T)
    np.testing.assert_allclose(np.diag(matrix), 0.0)
    for i in range(0, 40, 5):
        for j in range(0, 40, 3):
            assert matrix[i, j] == pytest.approx(drive_path(LAYOUT, points[i], points[j])[1])
    # Triangle inequality: d(i, k) <= d(i, j) + d(j, k) for all triples.
    assert (matrix[:, None, :] <= matrix[:, :, None] + matrix[None, :, :] + 1e-9).all()
    a = np.array([p.aisle for p in points])
    x = np.array([p.x_m for p in points])
    np.testing.assert_allclose(
        drive_lengths(LAYOUT, a, x, a[::-1], x[::-1]), matrix[np.arange(40), np.arange(40)[::-1]]
    )
    rect = drive_length_matrix(LAYOUT, points[:3], points[3:10])
    np.testing.assert_allclose(rect, matrix[:3, 3:10])


def test_points_off_the_network_are_rejected() -> None:
    with pytest.raises(InputError, match="aisle must be in 0..4"):
        drive_path(LAYOUT, AislePoint(5, 1.0), AislePoint(0, 1.0))
    with pytest.raises(InputError, match="x_m must lie between"):
        drive_length_matrix(LAYOUT, [AislePoint(0, 30.0)])


def test_layout_validation() -> None:
    with pytest.raises(InputError, match="row_spacing_m must be > 0"):
        AisleLayout(2, 0.0, 0.0, 0.0, 1.0, 4.0)
    with pytest.raises(InputError, match="n_rows"):
        AisleLayout(0, 0.0, 3.0, 0.0, 1.0, 4.0)
    with pytest.raises(InputError, match="x_east_m must be >= x_west_m"):
        AisleLayout(1, 0.0, 3.0, 5.0, 1.0, 4.0)


def test_from_world() -> None:
    rows = tuple(Row(i, 2.0 + 3.5 * i, -1.0 + 0.5 * i, 30.0, ()) for i in range(3))
    world = World("w", (), rows=rows, row_spacing_m=3.5, tree_spacing_m=1.0, headland_m=8.0)
    layout = AisleLayout.from_world(world)
    assert layout == AisleLayout(3, 2.0, 3.5, -1.0, 30.0, 8.0)
    assert layout.aisle_y(1) == pytest.approx(3.75)
    with pytest.raises(InputError, match="no rows"):
        AisleLayout.from_world(World("single", ()))
    with pytest.raises(InputError, match="headland_m must be > 0"):
        AisleLayout.from_world(World("h", (), rows=rows, row_spacing_m=3.5, headland_m=0.0))
    narrow = (rows[0], rows[1], Row(2, 6.9, 0.0, 30.0, ()))  # 1.4 m: no aisle between
    with pytest.raises(InputError, match=r"apart leave a gap under 0.5 x"):
        AisleLayout.from_world(World("u", (), rows=narrow, row_spacing_m=3.5, headland_m=8.0))


def test_rows_at_uneven_gaps_have_their_aisles_half_way_between() -> None:
    # rows at y = 2, 5.5 and 20 (a row left out, and more): aisles half-way between
    # them and half the 3.5 m spacing outside; drives across pay the real distance
    rows = (Row(0, 2.0, -1.0, 30.0, ()), Row(1, 5.5, -1.0, 30.0, ()), Row(2, 20.0, 0.0, 30.0, ()))
    world = World("u", (), rows=rows, row_spacing_m=3.5, tree_spacing_m=1.0, headland_m=8.0)
    layout = AisleLayout.from_world(world)
    assert layout.aisle_ys_m == (0.25, 3.75, 12.75, 21.75)
    np.testing.assert_allclose(layout.aisle_y(np.arange(4)), [0.25, 3.75, 12.75, 21.75])
    assert layout.aisle_of_y(12.0) == 2 and layout.aisle_of_y(4.0) == 1
    # aisle 1 at x = 5 to aisle 3 at x = 5: west headland line at -5, 10 + 10, then 18 across
    assert float(drive_lengths(layout, 1, 5.0, 3, 5.0)) == pytest.approx(38.0)
    path, length = drive_path(layout, AislePoint(1, 5.0), AislePoint(3, 5.0))
    np.testing.assert_allclose(path, [[5.0, 3.75], [-5.0, 3.75], [-5.0, 21.75], [5.0, 21.75]])
    assert length == pytest.approx(38.0)
    even = World("e", (), rows=rows[:2], row_spacing_m=3.5, tree_spacing_m=1.0, headland_m=8.0)
    assert AisleLayout.from_world(even).aisle_ys_m == ()  # evenly spaced: the plain grid
    with pytest.raises(InputError, match="aisle_ys_m must increase"):
        AisleLayout(3, 2.0, 3.5, -1.0, 30.0, 8.0, aisle_ys_m=(0.0, 3.0, 2.0, 9.0))


def test_headland_depots() -> None:
    depots = headland_depots(LAYOUT, 4)
    assert depots == headland_depots(LAYOUT, 4)
    assert len(set(depots)) == 4
    assert all(d.x_m in (LAYOUT.west_x_m, LAYOUT.east_x_m) for d in depots)
    assert depots[0] == AislePoint(0, LAYOUT.west_x_m)
    assert [d.aisle for d in depots] == sorted(d.aisle for d in depots)
    every = headland_depots(LAYOUT, 2 * LAYOUT.n_aisles)
    assert len(set(every)) == 2 * LAYOUT.n_aisles
    more = headland_depots(LAYOUT, 11)  # beyond the ends: robots share them, in turn
    assert len(more) == 11 and set(more) == set(every)
    with pytest.raises(InputError):
        headland_depots(LAYOUT, 0)


def test_arm_face_by_arm_and_tree_side() -> None:
    # A south side is worked from the aisle south of the row: the tree is on the left of
    # a base facing east.
    assert arm_face("left", "south") == 1 and arm_face("left", "north") == -1
    assert arm_face("right", "south") == -1 and arm_face("right", "north") == 1
    assert arm_face("both", "south") == 0 and arm_face("both", "north") == 0
    with pytest.raises(InputError):
        arm_face("up", "south")


def test_opposite_headings_on_one_aisle_turn_in_the_nearer_headland() -> None:
    # Aisle 1 at x = 2 and x = 5 (headland lines at -3 and 23): facing the same way
    # (or either way) 3 m; opposite ways out to the west line and back, 5 + 8 = 13 m.
    a, b = AislePoint(1, 2.0), AislePoint(1, 5.0)
    assert drive_lengths(LAYOUT, 1, 2.0, 1, 5.0, 1, 1) == pytest.approx(3.0)
    assert drive_lengths(LAYOUT, 1, 2.0, 1, 5.0, 0, -1) == pytest.approx(3.0)
    assert drive_lengths(LAYOUT, 1, 2.0, 1, 5.0, 1, -1) == pytest.approx(13.0)
    path, length = drive_path(LAYOUT, a, b, turn=True)
    assert length == pytest.approx(13.0)
    np.testing.assert_allclose(path, [[2.0, 11.75], [-3.0, 11.75], [5.0, 11.75]])
    # Near the east end the east line is nearer: 3 + 2 = 5 m.
    assert drive_lengths(LAYOUT, 1, 20.0, 1, 21.0, -1, 1) == pytest.approx(5.0)
    # Other aisles go through a headland anyway: the heading costs nothing more.
    assert drive_lengths(LAYOUT, 0, 0.0, 2, 1.0, 1, -1) == pytest.approx(14.0)


def test_faced_lengths_form_a_metric() -> None:
    rng = np.random.default_rng(5)
    points = _random_points(rng, 40)
    a = np.array([p.aisle for p in points])
    x = np.array([p.x_m for p in points])
    f = rng.choice([-1, 1], 40)
    d = drive_lengths(LAYOUT, a[:, None], x[:, None], a[None, :], x[None, :], f[:, None], f)
    np.testing.assert_allclose(d, d.T)
    np.testing.assert_allclose(np.diag(d), 0.0)
    assert (d[:, None, :] <= d[:, :, None] + d[None, :, :] + 1e-9).all()
    plain = drive_length_matrix(LAYOUT, points)
    assert (d >= plain - 1e-12).all()
