"""The compiled kernels against the pure-Python solvers they replaced (tours_reference)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tours_reference import numpy_held_karp_dp, reference_order

import orchard
from orchard.tours import EXACT_MAX_NODES, default_effort, solve_tour, tour_length, tour_of_points
from orchard.tours._kernels import held_karp_dp
from orchard.tours.exact import held_karp_order
from orchard.tours.heuristic import draw_kicks, heuristic_order

MODES = [
    (True, None, None),
    (True, 3, None),
    (False, None, None),
    (False, 2, None),
    (False, None, 4),
    (False, 0, 1),
]


def _matrix(n: int, seed: int) -> np.ndarray:
    pts = np.random.default_rng(seed).random((n, 3))
    return np.linalg.norm(pts[:, None] - pts[None, :], axis=2)


@pytest.mark.parametrize("b", [1, 2, 5, 9, 12])
def test_compiled_held_karp_dp_equals_the_numpy_dp(b):
    for seed in range(3):
        rng = np.random.default_rng([b, seed])
        w = _matrix(b, seed)
        if seed == 2:
            w = np.round(w, 1)  # many ties: both must break them towards the lowest index
        init = rng.random(b)
        last, parent = held_karp_dp(w, init)
        ref_last, ref_parent = numpy_held_karp_dp(w, init)
        assert np.array_equal(last, ref_last)
        assert np.array_equal(parent, ref_parent)


@pytest.mark.parametrize(("closed", "start", "end"), MODES)
def test_kernel_reproduces_the_python_three_opt_given_the_same_kicks(closed, start, end):
    for trial in range(12):
        rng = np.random.default_rng([trial, 7])
        n = int(rng.integers(6, 70))
        d = _matrix(n, 1000 + trial)
        if trial % 4 == 3:
            d = np.round(d, 1)  # ties everywhere
        effort = int(rng.integers(0, 60))
        m = n if closed else n + 1
        kicks = draw_kicks(m, trial, effort)
        ours = heuristic_order(d, start=start, end=end, closed=closed, seed=trial, effort=effort)
        ref = reference_order(
            d, start=start, end=end, closed=closed, seed=trial, effort=effort, kicks=kicks
        )
        assert np.array_equal(ours, ref), (trial, n, effort)


def test_solver_is_no_worse_than_the_old_three_opt_on_average():
    """tour_of_points (new kicks) vs the released pure-Python solver (its own kicks)."""
    ratios = []
    for trial in range(16):
        n = 20 + 4 * trial  # 20 .. 80 apples, a zone's shoulder first
        rng = np.random.default_rng([n, trial])
        pts = np.vstack([[0.0, -0.9, 0.0], rng.normal(size=(n, 3)) * 0.3])
        d = np.linalg.norm(pts[:, None] - pts[None, :], axis=2)
        ours = tour_of_points(pts, start=0, closed=True, seed=trial)
        old = reference_order(
            d, start=0, end=None, closed=True, seed=trial, effort=default_effort(n + 1)
        )
        ratios.append(ours.length / tour_length(d, old, closed=True))
    assert np.mean(ratios) <= 1.0 + 1e-3
    assert max(ratios) < 1.01


@pytest.mark.parametrize(("closed", "start", "end"), MODES)
def test_heuristic_matches_held_karp_up_to_the_exact_limit(closed, start, end):
    """On small instances the heuristic alone finds the proved optimum (nearly always)."""
    gaps = []
    for trial in range(10):
        n = 6 + trial % (EXACT_MAX_NODES - 5)  # 6 .. EXACT_MAX_NODES
        d = _matrix(n, 500 + trial)
        exact = solve_tour(d, start=start, end=end, closed=closed)
        assert exact.proved_optimal
        h = heuristic_order(d, start=start, end=end, closed=closed, seed=trial, effort=50)
        gaps.append(tour_length(d, h, closed=closed) / exact.length - 1)
    assert min(gaps) > -1e-12  # nothing beats the optimum
    assert sum(g < 1e-9 for g in gaps) >= 9


def test_held_karp_covers_twelve_apples_and_the_shoulder():
    pts = np.random.default_rng(3).random((13, 3))
    t = tour_of_points(pts, start=0, closed=True)
    assert t.proved_optimal
    d = np.linalg.norm(pts[:, None] - pts[None, :], axis=2)
    order = held_karp_order(d, start=0, end=None, closed=True)
    assert np.array_equal(t.order, order)


def test_same_tour_in_a_fresh_process():
    """Byte-identical orders across processes (numba's cached code vs this process)."""
    code = (
        "import json, numpy as np\n"
        "from orchard.tours import tour_of_points\n"
        "out = []\n"
        "for n, closed in ((11, True), (40, True), (90, False)):\n"
        "    pts = np.random.default_rng(n).random((n, 3))\n"
        "    t = tour_of_points(pts, start=0, closed=closed, seed=5, effort=80)\n"
        "    out.append([t.order.tolist(), t.length.hex()])\n"
        "print(json.dumps(out))\n"
    )
    root = str(Path(orchard.__file__).resolve().parents[1])  # this checkout's orchard
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]))
    here = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    ).stdout
    ours = []
    for n, closed in ((11, True), (40, True), (90, False)):
        pts = np.random.default_rng(n).random((n, 3))
        t = tour_of_points(pts, start=0, closed=closed, seed=5, effort=80)
        ours.append([t.order.tolist(), t.length.hex()])
    assert json.loads(here) == ours
