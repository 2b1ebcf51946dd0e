"""Zones against candidate density: the lattice spacing of the reach-aware cover.

For each spacing, every tree of the catalog's single trees and ``demo`` is zoned
with the default pipeline's pieces (``tree_coverage`` then ``cover_tree``, robot
``ur5-lift``, beta 1.7 m): zones, the candidate LP bound, distinct candidate sets,
and CPU seconds of the zoning (coverage + cover). The default spacing is
``orchard.reach.candidates.GRID_SPACING_M``.

Run: python benchmarks/candidates.py. Writes benchmarks/results/candidates.{md,json}.
"""

from __future__ import annotations

import sys
import time
from typing import Any

from _common import load_note, machine, say, write_results

from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.tasks import tree_tasks
from orchard.plan.tree_stage import _oracle, _scene, tree_seed
from orchard.reach.candidates import GRID_SPACING_M
from orchard.reach.cover import cover_tree, tree_coverage
from orchard.reach.sides import tree_sides
from orchard.world import load_world

WORLDS = ("paper-tree", "tall-spindle-tree", "fruiting-wall-tree", "wide-tree", "demo")
SPACINGS_M = (0.08, 0.10, 0.12, 0.15, 0.20)


def main() -> int:
    start = machine()
    robot = load_robot("ur5-lift")
    params = PlanParams()
    tasks = [t for w in WORLDS for t in tree_tasks(load_world(w), robot, params)]
    rows: list[dict[str, Any]] = []
    for h in SPACINGS_M:
        zones = cands = 0
        lp = cpu = 0.0
        for task in tasks:
            scene = _scene(task.wood, robot.swept_radius_m)
            oracle = _oracle(task.wood, scene, robot, params)
            sides = tree_sides(task.tree, task.layout, robot, params.move_margin_m)
            t0 = time.process_time()
            cov = tree_coverage(oracle, sides, task.tree.apple_xyz, task.tree.apple_radius_m,
                                task.beta_m / 2.0, spacing_m=h)  # fmt: skip
            tc = cover_tree(cov, task.tree.apple_xyz, tree_seed(params.seed, task.tree.id))
            cpu += time.process_time() - t0
            zones += len(tc.zones)
            lp += tc.candidate_lp_bound
            cands += tc.n_candidates
        rows.append({"spacing_m": h, "zones": zones, "candidate_lp_bound": lp,
                     "candidate_sets": cands, "cpu_s": cpu})  # fmt: skip
        say(f"spacing {h}: {zones} zones, LP {lp:.1f}, {cands} sets, {cpu:.1f} s")
    end = machine()
    data = {
        "benchmark": "candidates",
        "command": "python benchmarks/candidates.py",
        "trees": len(tasks),
        "default_spacing_m": GRID_SPACING_M,
        "rows": rows,
        "machine_start": start,
        "machine_end": end,
        "load_note": load_note(start, end),
    }
    lines = [
        "# Zones against candidate density (reach-aware cover)",
        "",
        f"Command: `{data['command']}`. {len(tasks)} trees (catalog single trees and demo), "
        f"robot `ur5-lift`, beta 1.7 m; zoning only (coverage + cover). Default spacing "
        f"{GRID_SPACING_M} m.",
        "",
        "| lattice spacing | zones | sum of candidate LP bounds | distinct candidate sets "
        "| zoning CPU |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['spacing_m']:.2f} m | {r['zones']} | {r['candidate_lp_bound']:.1f} | "
            f"{r['candidate_sets']} | {r['cpu_s']:.1f} s |"
        )
    lines += ["", "- " + data["load_note"], ""]
    write_results("candidates", data, "\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
