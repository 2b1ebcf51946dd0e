"""Procedural trees: ``grow_tree(form, seed=...)`` and the HOPP-like ``paper_tree``.

A tree is grown in its local frame (trunk base at the origin), its apples
hung on the fruiting wood, then everything is moved to ``base_xyz``. The
same form, seed and arguments give bit-identical arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np

from orchard.errors import InputError
from orchard.world import forms
from orchard.world.fruit import place_apples
from orchard.world.skeleton import Skeleton
from orchard.world.tree import Tree

MIN_HALF_WIDTH_M = 0.15
PAPER_TREE_APPLES = 349
PAPER_TREE_SPREAD_M = 5.0


@dataclass(frozen=True)
class FormSpec:
    """How to grow one canopy form and how many apples it carries by default."""

    build: Callable[[np.random.Generator, Skeleton], None]
    apples: tuple[int, int]  # inclusive range of the default apple count
    description: str


FORMS: dict[str, FormSpec] = {
    "tall-spindle": FormSpec(forms.tall_spindle, (100, 200), "central leader, ~3 m, ~1 m cone"),
    "fruiting-wall": FormSpec(forms.fruiting_wall, (100, 200), "planar wall, ~0.9 m deep"),
    "wide": FormSpec(forms.wide, (250, 400), "open-centre tree, canopy 4-5 m across"),
}


def _check_seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def _grow(
    form: str,
    build: Callable[[np.random.Generator, Skeleton], None],
    *,
    seed: int,
    tree_id: str,
    base_xyz: Sequence[float] | np.ndarray,
    half_width_x_m: float | None,
    n_apples: int | None,
    default_apples: tuple[int, int],
) -> Tree:
    rng = np.random.default_rng(_check_seed(seed))
    default_n = int(rng.integers(default_apples[0], default_apples[1] + 1))
    if n_apples is not None and (
        isinstance(n_apples, bool) or not isinstance(n_apples, int | np.integer) or n_apples < 0
    ):
        raise InputError(f"n_apples must be a non-negative integer, got {n_apples!r}")
    if half_width_x_m is not None and not (float(half_width_x_m) >= MIN_HALF_WIDTH_M):
        raise InputError(
            f"half_width_x_m must be at least {MIN_HALF_WIDTH_M} m, got {half_width_x_m!r}"
        )
    base = np.asarray(base_xyz, dtype=np.float64).reshape(-1)
    if base.shape != (3,) or not np.all(np.isfinite(base)):
        raise InputError(f"base_xyz must be three finite numbers, got {base_xyz!r}")
    hw = None if half_width_x_m is None else float(half_width_x_m)
    sk = Skeleton(half_width_m=hw)
    build(rng, sk)
    p0, p1, radius = sk.capsules()
    if n_apples is None:  # a tree pruned to a narrow slot bears less
        share = sk.kept_fruit_m / sk.grown_fruit_m if sk.grown_fruit_m > 0 else 0.0
        count = int(round(default_n * share))
    else:
        count = int(n_apples)
    xyz, apple_r = place_apples(
        rng, sk.fruiting, (p0, p1, radius), count, hw, form, exact=n_apples is not None
    )
    return Tree(
        id=tree_id,
        base_xyz=base,
        apple_xyz=xyz + base,
        apple_radius_m=apple_r,
        branch_p0=p0 + base,
        branch_p1=p1 + base,
        branch_radius_m=radius,
        form=form,
    )


def grow_tree(
    form: str,
    *,
    seed: int,
    tree_id: str = "t0",
    base_xyz: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
    half_width_x_m: float | None = None,
    n_apples: int | None = None,
) -> Tree:
    """A procedural tree of ``form`` (see :data:`FORMS`) standing at ``base_xyz``.

    ``half_width_x_m`` keeps all wood and apples (their whole surface) within
    ``|x - base_x| <= half_width_x_m`` (a tree's slot in a row; at least
    0.15 m). ``n_apples`` defaults to a seeded draw from the form's range,
    scaled by the share of fruiting wood left after clipping to the slot (and
    capped by what fits); an explicit ``n_apples`` is exact or an InputError.
    """
    spec = FORMS.get(form)
    if spec is None:
        raise InputError(f"unknown tree form {form!r} (have: {', '.join(FORMS)})")
    return _grow(
        form,
        spec.build,
        seed=seed,
        tree_id=tree_id,
        base_xyz=base_xyz,
        half_width_x_m=half_width_x_m,
        n_apples=n_apples,
        default_apples=spec.apples,
    )


def paper_tree(seed: int = 0) -> Tree:
    """A wide tree with exactly 349 apples, sized like the HOPP paper's tree.

    Its canopy spread is calibrated so that zoning with ``beta = 1.75`` m
    gives 10-20 zones (the paper: 16 at 1.75 and 9 at 2.2 on its 349-apple tree).
    """
    build = partial(forms.wide, spread_m=PAPER_TREE_SPREAD_M)
    return _grow(
        "wide",
        build,
        seed=seed,
        tree_id="t0",
        base_xyz=(0.0, 0.0, 0.0),
        half_width_x_m=None,
        n_apples=PAPER_TREE_APPLES,
        default_apples=FORMS["wide"].apples,
    )
