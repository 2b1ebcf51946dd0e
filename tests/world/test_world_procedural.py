import numpy as np
import pytest

from orchard.errors import InputError
from orchard.world import FORMS, Tree, grow_tree, paper_tree

FORM_NAMES = sorted(FORMS)


def brute_wood_gap(tree: Tree) -> np.ndarray:
    """Apple-surface to capsule-surface gaps, all pairs (n_apples, n_capsules), no k-d tree."""
    p = tree.apple_xyz[:, None, :]
    a, b = tree.branch_p0[None], tree.branch_p1[None]
    d = b - a
    t = np.clip(np.sum((p - a) * d, axis=2) / np.sum(d * d, axis=2), 0, 1)
    dist = np.linalg.norm(p - (a + t[..., None] * d), axis=2)
    return dist - tree.apple_radius_m[:, None] - tree.branch_radius_m[None, :]


def brute_apple_gap(tree: Tree) -> np.ndarray:
    x = tree.apple_xyz
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    gap = d - tree.apple_radius_m[:, None] - tree.apple_radius_m[None]
    np.fill_diagonal(gap, np.inf)
    return gap


@pytest.mark.parametrize("form", FORM_NAMES)
@pytest.mark.parametrize("seed", [0, 1, 5, 123])
def test_apples_clear_wood_and_each_other(form: str, seed: int) -> None:
    tree = grow_tree(form, seed=seed, base_xyz=(3.0, -2.0, 0.0))
    assert tree.n_apples > 0 and len(tree.branch_p0) > 0
    assert brute_wood_gap(tree).min() >= 0.0
    assert brute_apple_gap(tree).min() >= 0.0
    assert np.all((tree.apple_radius_m >= 0.035) & (tree.apple_radius_m <= 0.04))
    assert np.all(tree.apple_xyz[:, 2] - tree.apple_radius_m > 0.0)


@pytest.mark.parametrize("form", FORM_NAMES)
def test_default_sizes_match_form(form: str) -> None:
    lo, hi = FORMS[form].apples
    for seed in range(3):
        tree = grow_tree(form, seed=seed)
        assert lo <= tree.n_apples <= hi
        r = tree.branch_radius_m
        assert 0.05 <= r.max() <= 0.11  # trunk
        assert 0.007 <= r.min() <= 0.02  # fruiting wood
        ext = np.ptp(tree.bounds(), axis=0)
        if form == "tall-spindle":
            assert 2.7 < ext[2] < 3.5 and ext[0] < 1.3 and ext[1] < 1.3
        elif form == "fruiting-wall":
            assert 2.4 < ext[2] < 3.3 and ext[1] < 1.0 and 0.9 < ext[0] < 1.4
        else:
            assert 3.0 < max(ext[0], ext[1]) < 6.0


@pytest.mark.parametrize("form", FORM_NAMES)
def test_branches_taper_outward_along_each_chain(form: str) -> None:
    tree = grow_tree(form, seed=2)
    # consecutive capsules of one chain share an end point; radius never grows outward
    joined = np.all(tree.branch_p1[:-1] == tree.branch_p0[1:], axis=1)
    r = tree.branch_radius_m
    assert np.all(r[1:][joined] <= r[:-1][joined])


def test_paper_tree_has_349_apples_and_a_wide_canopy() -> None:
    tree = paper_tree()
    assert tree.n_apples == 349
    assert tree.form == "wide"
    ext = np.ptp(tree.bounds(), axis=0)
    assert 4.0 <= max(ext[0], ext[1]) <= 6.0
    assert brute_wood_gap(tree).min() >= 0.0 and brute_apple_gap(tree).min() >= 0.0
    assert paper_tree(1).n_apples == 349


@pytest.mark.parametrize("form", FORM_NAMES)
@pytest.mark.parametrize("half_width", [0.2, 0.47])
def test_half_width_is_respected(form: str, half_width: float) -> None:
    bx = 10.0
    tree = grow_tree(form, seed=4, base_xyz=(bx, 0.0, 0.0), half_width_x_m=half_width)
    r = tree.branch_radius_m
    for end in (tree.branch_p0, tree.branch_p1):
        assert np.all(np.abs(end[:, 0] - bx) + r <= half_width + 1e-9)
    assert np.all(np.abs(tree.apple_xyz[:, 0] - bx) + tree.apple_radius_m <= half_width + 1e-9)
    assert tree.n_apples > 0


def test_same_seed_same_arrays_different_seed_different() -> None:
    for form in FORM_NAMES:
        a, b = grow_tree(form, seed=9), grow_tree(form, seed=9)
        c = grow_tree(form, seed=10)
        for name in ("apple_xyz", "apple_radius_m", "branch_p0", "branch_p1", "branch_radius_m"):
            assert np.array_equal(getattr(a, name), getattr(b, name))
        assert a.apple_xyz.shape != c.apple_xyz.shape or not np.array_equal(
            a.apple_xyz, c.apple_xyz
        )
        assert not np.array_equal(a.branch_p1[:3], c.branch_p1[:3])


def test_n_apples_is_exact_and_base_moves_the_tree() -> None:
    tree = grow_tree("tall-spindle", seed=1, n_apples=42)
    assert tree.n_apples == 42
    moved = grow_tree("tall-spindle", seed=1, n_apples=42, base_xyz=(1.0, 2.0, 0.5))
    assert np.allclose(moved.apple_xyz - tree.apple_xyz, [1.0, 2.0, 0.5])
    assert np.allclose(moved.branch_p0 - tree.branch_p0, [1.0, 2.0, 0.5])
    assert grow_tree("wide", seed=1, n_apples=0).n_apples == 0


@pytest.mark.parametrize(
    ("kwargs", "quoted"),
    [
        ({"form": "palm", "seed": 0}, "'palm'"),
        ({"form": "wide", "seed": -1}, "-1"),
        ({"form": "wide", "seed": 0, "n_apples": -5}, "-5"),
        ({"form": "wide", "seed": 0, "half_width_x_m": 0.05}, "0.05"),
        ({"form": "tall-spindle", "seed": 0, "n_apples": 100000}, "100000"),
    ],
)
def test_bad_arguments_raise_input_error_quoting_the_value(kwargs: dict, quoted: str) -> None:
    form = kwargs.pop("form")
    with pytest.raises(InputError, match=quoted):
        grow_tree(form, **kwargs)
