"""Zones across trees: what zoning each tree apart costs on a block's rows.

The planner zones every tree apart (a zone picks apples of one tree), the HOPP
setting. In a block the trees of a row stand closer than the arm reaches (1 m
apart against a zone diameter of 1.7 m for ``ur5-lift``), so one shoulder
position could pick the facing sides of two neighbours. This measures how many
zones that leaves on the table: one row of each catalog block is planned

- as it is: its trees zoned apart (a world of that row alone; each tree's wood
  includes its neighbours', as in the block);
- as one tree: the row's apples and branch capsules joined into a single tree, a
  row of its own as a hedge given whole is (``orchard/world/given.py:
  row_of_one``: worked from the row's two aisles, its shoulders on their side of the
  row's line), so the reach-aware cover runs over the whole row, cut into windows of
  at least 6 m as any long tree is (``orchard/reach/windows.py``).

Both plans use the default parameters and one robot in this process, and are
written to a temporary folder and checked by the independent validator. The
candidate bound is each plan's ``zones_candidate_bound`` (for the joined row the
bound of its windows' LPs joined, ``orchard/reach/windows.py``).

Run: python benchmarks/cross_tree.py [--rows 1]
Writes benchmarks/results/cross_tree.md and cross_tree.json.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from _common import load_note, machine, say, write_results

from orchard.fleet import load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.pipeline import plan_world
from orchard.validate import validate_plan
from orchard.world import load_world
from orchard.world.given import row_of_one
from orchard.world.tree import Tree, World

BLOCKS = ("tall-spindle-block", "fruiting-wall-block")
ROBOT = "ur5-lift"


def row_world(block: World, row: int) -> World:
    """The block's row ``row`` alone, its trees as they are."""
    ids = set(block.rows[row].tree_ids)
    trees = tuple(t for t in block.trees if t.id in ids)
    return World(
        name=f"{block.name}-row{row}",
        trees=trees,
        rows=(block.rows[row],),
        row_spacing_m=block.row_spacing_m,
        tree_spacing_m=block.tree_spacing_m,
        headland_m=block.headland_m,
    )


def joined_world(row: World) -> World:
    """The row's trees as one tree (apples and capsules joined), a row of its own."""
    trees = row.trees
    tree = Tree(
        id="t0",
        base_xyz=np.mean([t.base_xyz for t in trees], axis=0),
        apple_xyz=np.vstack([t.apple_xyz for t in trees]),
        apple_radius_m=np.concatenate([t.apple_radius_m for t in trees]),
        branch_p0=np.vstack([t.branch_p0 for t in trees]),
        branch_p1=np.vstack([t.branch_p1 for t in trees]),
        branch_radius_m=np.concatenate([t.branch_radius_m for t in trees]),
        form="joined",
    )
    return row_of_one(
        f"{row.name}-joined", tree, row_spacing_m=row.row_spacing_m, headland_m=row.headland_m
    )


def planned(world: World, robot: Any, tmp: Path) -> dict[str, Any]:
    t0 = time.process_time()
    plan = plan_world(world, robot, PlanParams())
    cpu = time.process_time() - t0
    out = tmp / world.name
    write_plan(plan, out)
    findings = validate_plan(out)
    m = plan.metrics
    return {
        "trees": len(world.trees),
        "apples": world.n_apples,
        "zones": m.zones,
        "candidate_bound": m.zones_candidate_bound,
        "unreachable": m.unreachable,
        "cpu_s": round(cpu, 1),
        "findings": len(findings),
    }


def markdown(rows: list[dict[str, Any]], start: dict[str, Any], end: dict[str, Any]) -> str:
    lines = [
        "# Zones across trees: a block's row zoned tree by tree and as one tree",
        "",
        "Command: `python benchmarks/cross_tree.py`. Robot `ur5-lift`, default parameters "
        "(zone diameter 1.7 m), one robot, one process. 'apart' is the planner as it is "
        "(each tree zoned apart, its neighbours' wood included); 'joined' plans the same "
        "apples and branch capsules as one tree, a row of its own (worked from its two "
        "aisles), so a zone may pick apples of two neighbouring trees. Candidate bound: "
        "`zones_candidate_bound` of each plan (the joined row's joins its windows' LPs, "
        "docs/zoning.md). Findings: the independent "
        "validator on the written plan folder.",
        "",
        "| row | trees | apples | zones apart | zones joined | joined / apart | "
        "candidate bound apart / joined | unreachable apart / joined | CPU apart / joined "
        "| findings apart / joined |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        a, j = r["apart"], r["joined"]
        lines.append(
            f"| {r['row']} | {a['trees']} | {a['apples']} | {a['zones']} | {j['zones']} | "
            f"{j['zones'] / a['zones']:.2f} | {a['candidate_bound']} / {j['candidate_bound']} | "
            f"{a['unreachable']} / {j['unreachable']} | {a['cpu_s']} s / {j['cpu_s']} s | "
            f"{a['findings']} / {j['findings']} |"
        )
    lines += ["", f"- {load_note(start, end)}", ""]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=1, help="rows of each block (from row 0)")
    args = ap.parse_args()
    robot = load_robot(ROBOT)
    start = machine()
    rows = []
    with tempfile.TemporaryDirectory(prefix="orchard-cross-") as tmp:
        for name in BLOCKS:
            block = load_world(name)
            for r in range(min(args.rows, len(block.rows))):
                row = row_world(block, r)
                say(f"{row.name}: {len(row.trees)} trees, {row.n_apples} apples")
                apart = planned(row, robot, Path(tmp))
                joined = planned(joined_world(row), robot, Path(tmp))
                say(f"  zones apart {apart['zones']}, joined {joined['zones']}")
                rows.append({"row": row.name, "apart": apart, "joined": joined})
    end = machine()
    write_results("cross_tree", {"rows": rows, "machine": start}, markdown(rows, start, end))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
