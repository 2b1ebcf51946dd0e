import numpy as np
import pytest

from orchard.errors import InputError
from orchard.world import grow_tree, position_seed, single_tree_world, tile_orchard

BLOCK = dict(
    rows=3,
    trees_per_row=4,
    row_spacing_m=3.5,
    tree_spacing_m=1.0,
    form="tall-spindle",
    seed=5,
    headland_m=4.0,
)


def test_layout_ids_rows_and_spacing() -> None:
    world = tile_orchard("b", **BLOCK, missing=[(1, 2)], origin=(10.0, -1.0))
    assert len(world.trees) == 11
    assert [r.index for r in world.rows] == [0, 1, 2]
    row1 = world.rows[1]
    assert row1.tree_ids == ("t4", "t5", "t7")
    assert row1.y_m == pytest.approx(2.5)
    assert (row1.x_start_m, row1.x_end_m) == (10.0, 13.0)
    t7 = world.tree("t7")
    assert t7.row == 1 and np.allclose(t7.base_xyz, [13.0, 2.5, 0.0])
    assert (world.row_spacing_m, world.tree_spacing_m, world.headland_m) == (3.5, 1.0, 4.0)
    assert world.n_apples == sum(t.n_apples for t in world.trees)


def test_slots_and_aisles_are_respected() -> None:
    world = tile_orchard("b", **BLOCK)
    half = 1.0 / 2 - 0.03
    for t in world.trees:
        lo, hi = t.bounds()
        assert lo[0] >= t.base_xyz[0] - half - 1e-9 and hi[0] <= t.base_xyz[0] + half + 1e-9
        assert hi[1] - t.base_xyz[1] < 3.5 / 2 and t.base_xyz[1] - lo[1] < 3.5 / 2


def test_row_extent_is_the_planting_line_even_with_end_trees_missing() -> None:
    world = tile_orchard("b", **BLOCK, missing=[(0, 0), (0, 3)] + [(2, j) for j in range(4)])
    assert (world.rows[0].x_start_m, world.rows[0].x_end_m) == (0.0, 3.0)
    assert world.rows[0].tree_ids == ("t1", "t2") and world.rows[2].tree_ids == ()


def test_tree_geometry_does_not_depend_on_neighbours() -> None:
    full = tile_orchard("a", **BLOCK)
    gappy = tile_orchard("b", **{**BLOCK, "trees_per_row": 6}, missing=[(1, 0), (1, 2), (0, 3)])
    for tree in gappy.trees:
        i, j = divmod(int(tree.id[1:]), 6)
        if j >= 4:
            continue
        same = full.tree(f"t{i * 4 + j}")
        assert np.array_equal(tree.apple_xyz, same.apple_xyz)
        assert np.array_equal(tree.branch_p0, same.branch_p0)
        assert np.array_equal(tree.branch_radius_m, same.branch_radius_m)
    expected = grow_tree(
        "tall-spindle",
        seed=position_seed(5, 2, 1),
        tree_id="t9",
        base_xyz=(1.0, 7.0, 0.0),
        half_width_x_m=0.47,
    )
    assert np.array_equal(full.tree("t9").apple_xyz, expected.apple_xyz)


def test_missing_fraction_is_seeded_and_keeps_ids() -> None:
    a = tile_orchard("a", **{**BLOCK, "trees_per_row": 10}, missing_fraction=0.3)
    b = tile_orchard("b", **{**BLOCK, "trees_per_row": 10}, missing_fraction=0.3)
    ids = [t.id for t in a.trees]
    assert ids == [t.id for t in b.trees]
    assert 0 < 30 - len(ids) < 30
    assert set(ids) <= {f"t{k}" for k in range(30)}
    c = tile_orchard("c", **{**BLOCK, "trees_per_row": 10, "seed": 6}, missing_fraction=0.3)
    assert ids != [t.id for t in c.trees]


@pytest.mark.parametrize(
    ("change", "quoted"),
    [
        ({"rows": 0}, "rows must be a positive integer, got 0"),
        ({"trees_per_row": 2.5}, "2.5"),
        ({"row_spacing_m": -3.0}, "-3.0"),
        ({"tree_spacing_m": 0.2}, "0.2"),
        ({"headland_m": float("nan")}, "nan"),
        ({"form": "bonsai"}, "'bonsai'"),
        ({"seed": -2}, "-2"),
        ({"missing_fraction": 1.0}, "1.0"),
        ({"missing": [(3, 0)]}, r"\(3, 0\)"),
        ({"row_spacing_m": 0.8}, "row_spacing_m=0.8 leaves no aisle"),
    ],
)
def test_bad_parameters_raise_input_error(change: dict, quoted: str) -> None:
    with pytest.raises(InputError, match=quoted):
        tile_orchard("x", **{**BLOCK, **change})


def test_single_tree_world_has_no_rows() -> None:
    tree = grow_tree("wide", seed=0)
    world = single_tree_world("one", tree)
    assert world.rows == () and world.trees == (tree,) and world.n_apples == tree.n_apples
