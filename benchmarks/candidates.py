"""Zones against candidate density: the lattice spacing of the reach-aware cover, and
the refinement around the LP's support.

For each candidate set, every tree of the catalog's single trees and ``demo`` is
zoned with the default pipeline's pieces (``tree_coverage`` then ``cover_tree``, robot
``ur5-lift``, beta 1.7 m): zones, the candidate LP bound, distinct candidate sets,
and CPU seconds of the zoning (coverage + cover). Candidate sets: plain lattices of
several spacings (no refinement levels), and lattices refined around the LP's support
(``orchard.reach.candidates.REFINE_LEVELS_M``; the default is
``GRID_SPACING_M`` refined at ``REFINE_LEVELS_M``).

Then, at the default spacing, each tree's cover against the exact minimum cover over
the same candidates (HiGHS ILP, time-limited: a yardstick, never part of a plan).

Run: python benchmarks/candidates.py. Writes benchmarks/results/candidates.{md,json}.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from _common import load_note, machine, say, write_results
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import csr_matrix

from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.tasks import tree_tasks
from orchard.plan.tree_stage import _scene, reach_oracle, tree_seed
from orchard.reach import reach_bound, workspace
from orchard.reach.approach import arm_sweep
from orchard.reach.candidates import GRID_SPACING_M, REFINE_LEVELS_M
from orchard.reach.cover import (
    DOMINANCE_M,
    Coverage,
    cover_tree,
    tree_coverage,
)
from orchard.reach.setops import drop_near_dominated, unique_rows
from orchard.reach.sides import tree_sides
from orchard.world import load_world
from orchard.zones import zone_lower_bound
from orchard.zones.coverage import drop_dominated

WORLDS = ("paper-tree", "tall-spindle-tree", "fruiting-wall-tree", "wide-tree", "demo")
CONFIGS: tuple[tuple[float, tuple[float, ...]], ...] = (
    (0.08, ()), (0.10, ()), (0.12, ()), (0.15, ()), (0.20, ()), (0.30, ()),
    (0.30, (0.15,)), (0.30, (0.15, 0.075)), (0.30, (0.15, 0.075, 0.0375)),
    (0.20, (0.1, 0.05)),
)  # fmt: skip
ILP_TIME_LIMIT_S = 60.0
CERTIFY_CELL_M = 0.06


def optimum(cov: Coverage) -> tuple[int | None, bool, int]:
    """The exact minimum cover over the candidates (HiGHS ILP, 60 s per tree, a yardstick
    only): (zones or None, proved optimal, sets after dominance)."""
    cols = np.flatnonzero(cov.cov.any(axis=0))
    rows = unique_rows(cov.cov[:, cols])
    rows = rows[drop_near_dominated(cov.cands[rows], cov.cov[np.ix_(rows, cols)], DOMINANCE_M)]
    mat, _ = drop_dominated(csr_matrix(cov.cov[np.ix_(rows, cols)].astype(float)), rows)
    res = milp(
        c=np.ones(mat.shape[0]),
        constraints=LinearConstraint(mat.T.tocsr(), lb=1.0, ub=np.inf),
        integrality=np.ones(mat.shape[0]),
        bounds=Bounds(0.0, 1.0),
        options={"time_limit": ILP_TIME_LIMIT_S},
    )
    k = None if res.x is None else int(round(float(res.x.sum())))
    return k, res.status == 0, int(mat.shape[0])


def main() -> int:
    start = machine()
    robot = load_robot("ur5-lift")
    params = PlanParams()
    named = [(w, t) for w in WORLDS for t in tree_tasks(load_world(w), robot, params)]
    tasks = [t for _, t in named]
    rows: list[dict[str, Any]] = []
    for h, levels in CONFIGS:
        zones = cands = 0
        lp = cpu = 0.0
        for task in tasks:
            scene = _scene(task.wood, robot.swept_radius_m)
            oracle = reach_oracle(task.wood, scene, robot, params)
            sides = tree_sides(task.tree, task.layout, robot, params.move_margin_m)
            t0 = time.process_time()
            cov = tree_coverage(oracle, sides, task.tree.apple_xyz, task.tree.apple_radius_m,
                                task.beta_m / 2.0, spacing_m=h, levels_m=levels)  # fmt: skip
            tc = cover_tree(cov, task.tree.apple_xyz, tree_seed(params.seed, task.tree.id))
            cpu += time.process_time() - t0
            zones += len(tc.zones)
            lp += tc.candidate_lp_bound
            cands += tc.n_candidates
        rows.append({"spacing_m": h, "levels_m": list(levels), "zones": zones,
                     "candidate_lp_bound": lp, "candidate_sets": cands, "cpu_s": cpu})  # fmt: skip
        say(f"spacing {h} {levels}: {zones} zones, LP {lp:.1f}, {cands} sets, {cpu:.1f} s")
    say(f"exact optimum over the default candidates ({GRID_SPACING_M} m), per tree ...")
    exact: list[dict[str, Any]] = []
    for world, task in named:
        scene = _scene(task.wood, robot.swept_radius_m)
        oracle = reach_oracle(task.wood, scene, robot, params)
        sides = tree_sides(task.tree, task.layout, robot, params.move_margin_m)
        cov = tree_coverage(oracle, sides, task.tree.apple_xyz, task.tree.apple_radius_m,
                            task.beta_m / 2.0)  # fmt: skip
        tc = cover_tree(cov, task.tree.apple_xyz, tree_seed(params.seed, task.tree.id))
        k, proved, sets = optimum(cov)
        picked = np.sort(np.concatenate([z.apples for _, z in tc.zones]))
        radius_m, stop_m = arm_sweep(robot.arm_radius_m, robot.arm_clearance_m,
                                     params.stem_allowance_m)  # fmt: skip
        t0 = time.process_time()
        certified = reach_bound(
            [workspace(s) for s in sides], task.tree.apple_xyz[picked],
            task.tree.apple_radius_m[picked], (task.wood.p0, task.wood.p1, task.wood.radius_m),
            reach_m=task.beta_m / 2.0, shoulder_radius_m=robot.swept_radius_m,
            arm_radius_m=radius_m, stop_m=stop_m, min_cell_m=CERTIFY_CELL_M,
        )  # fmt: skip
        exact.append({"tree": f"{world} {task.tree.id}", "zones": len(tc.zones), "optimum": k,
                      "proved": proved, "sets": sets, "lp": tc.candidate_lp_bound,
                      "certified": certified.value, "certify_cpu_s": time.process_time() - t0,
                      "obstacle_free": zone_lower_bound(task.tree.apple_xyz[picked],
                                                        task.beta_m).value})  # fmt: skip
    end = machine()
    data = {
        "benchmark": "candidates",
        "command": "python benchmarks/candidates.py",
        "trees": len(tasks),
        "default_spacing_m": GRID_SPACING_M,
        "default_levels_m": list(REFINE_LEVELS_M),
        "rows": rows,
        "exact": exact,
        "machine_start": start,
        "machine_end": end,
        "load_note": load_note(start, end),
    }
    lines = [
        "# Zones against candidate density (reach-aware cover)",
        "",
        f"Command: `{data['command']}`. {len(tasks)} trees (catalog single trees and demo), "
        f"robot `ur5-lift`, beta 1.7 m; zoning only (coverage + cover). Default: a "
        f"{GRID_SPACING_M} m lattice refined around the LP's support at "
        f"{', '.join(f'{x} m' for x in REFINE_LEVELS_M)}.",
        "",
        "| lattice spacing | refined at | zones | sum of candidate LP bounds "
        "| distinct candidate sets | zoning CPU |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        refined = ", ".join(f"{x} m" for x in r["levels_m"]) or "-"
        default = r["spacing_m"] == GRID_SPACING_M and tuple(r["levels_m"]) == REFINE_LEVELS_M
        lines.append(
            f"| {r['spacing_m']:.2f} m | {refined}{' (default)' if default else ''} | "
            f"{r['zones']} | {r['candidate_lp_bound']:.1f} | {r['candidate_sets']} | "
            f"{r['cpu_s']:.1f} s |"
        )
    lines += [
        "",
        "The cover against the exact optimum over the default candidates: "
        f"HiGHS ILP on all candidate sets, {ILP_TIME_LIMIT_S:.0f} s per tree (a yardstick, "
        "not part of the planner).",
        "",
        "Bounds beside it: the candidate LP bound (over these candidates only), the "
        "certified reach-aware bound (`orchard.reach.reach_bound`, cells down to "
        f"{CERTIFY_CELL_M} m, valid for every shoulder position in the workspaces) and the "
        "certified obstacle-free bound (apples pairwise farther than beta).",
        "",
        "| tree | zones | exact optimum | proved | LP bound | certified reach bound "
        "| obstacle-free bound | certify CPU | sets |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for e in exact:
        lines.append(
            f"| {e['tree']} | {e['zones']} | {e['optimum']} | {'yes' if e['proved'] else 'no'} | "
            f"{e['lp']:.2f} | {e['certified']:.2f} | {e['obstacle_free']} | "
            f"{e['certify_cpu_s']:.1f} s | {e['sets']} |"
        )
    lines.append(
        f"| all | {sum(e['zones'] for e in exact)} | "
        f"{sum(e['optimum'] or 0 for e in exact)} | | {sum(e['lp'] for e in exact):.1f} | "
        f"{sum(e['certified'] for e in exact):.1f} | "
        f"{sum(e['obstacle_free'] for e in exact)} | | |"
    )
    lines += ["", "- " + data["load_note"], ""]
    write_results("candidates", data, "\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
