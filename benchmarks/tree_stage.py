"""CPU time per apple of the per-tree stage: this checkout against an earlier commit.

Both are measured in the same run, one after the other, each in its own process
(``python -c`` with that checkout first on ``sys.path``): the earlier commit is
checked out into a temporary git worktree, which is removed afterwards. Each
process plans every tree of the worlds below with ``tree_tasks`` / ``run_task`` (the
engine's unit of work) and reports ``time.process_time`` per tree, the least of
``REPEATS`` runs (the plans are identical; the minimum filters out the machine's
other work). One warm-up
tree is planned first and not counted, so one-time costs (imports, numba's compiled
kernels loading from their cache) are excluded; the warm-up time is reported.

Worlds: the catalog's single trees and ``demo`` (the trees of
``benchmarks/collision.py``), and the first 12 trees of ``tall-spindle-block``.

Run: python benchmarks/tree_stage.py [BASE_COMMIT]   (default: the commit before
this file's zoning rewrite, 8c488ab). Writes benchmarks/results/tree_stage.{md,json}.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from _common import load_note, machine, say, write_results

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_BASE = "8c488ab"
REPEATS = 3  # each tree is planned this many times in a row; the least CPU time counts
GROUPS = {
    "collision trees": [("paper-tree", None), ("tall-spindle-tree", None),
                        ("fruiting-wall-tree", None), ("wide-tree", None), ("demo", None)],
    "tall-spindle-block, 12 trees": [("tall-spindle-block", 12)],
}  # fmt: skip

MEASURE = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
import orchard
from orchard.params import PlanParams
from orchard.plan.tasks import run_task, tree_tasks
robot = orchard.load_robot("ur5-lift")
groups = json.loads(sys.argv[2])
REPEATS = int(sys.argv[3])
tasks = {g: [] for g in groups}
for g, worlds in groups.items():
    for name, limit in worlds:
        ts = tree_tasks(orchard.load_world(name), robot, PlanParams())
        tasks[g] += ts[:limit] if limit else ts
warm = tasks[next(iter(groups))][-1]
t = time.process_time(); run_task(warm); warm_s = time.process_time() - t
out = {"warmup_cpu_s": warm_s, "groups": {}}
for g, ts in tasks.items():
    rows = []
    for task in ts:
        best = float("inf")
        for _ in range(REPEATS):
            t = time.process_time(); tp = run_task(task); best = min(best, time.process_time() - t)
        rows.append({"tree": task.tree.id, "apples": task.tree.n_apples, "cpu_s": best,
                     "zones": len(tp.zones), "unreachable": len(tp.unreachable)})
    out["groups"][g] = rows
print(json.dumps(out))
"""


def measure(checkout: Path) -> dict[str, Any]:
    res = subprocess.run(
        [sys.executable, "-c", MEASURE, str(checkout), json.dumps(GROUPS), str(REPEATS)],
        capture_output=True, text=True, check=True, cwd=checkout,
    )  # fmt: skip
    return json.loads(res.stdout.strip().splitlines()[-1])


def summary(m: dict[str, Any]) -> dict[str, dict[str, float]]:
    out = {}
    for g, rows in m["groups"].items():
        cpu = sum(r["cpu_s"] for r in rows)
        apples = sum(r["apples"] for r in rows)
        out[g] = {
            "trees": len(rows),
            "apples": apples,
            "cpu_s": cpu,
            "ms_per_apple": 1000.0 * cpu / apples,
            "zones": sum(r["zones"] for r in rows),
            "unreachable": sum(r["unreachable"] for r in rows),
        }
    return out


def main() -> int:
    base = sys.argv[1] if len(sys.argv) > 1 else DEFAULT_BASE
    start = machine()
    with tempfile.TemporaryDirectory(prefix="orchard-base-") as tmp:
        wt = Path(tmp) / "base"
        subprocess.run(["git", "worktree", "add", "--detach", str(wt), base], cwd=ROOT,
                       check=True, capture_output=True)  # fmt: skip
        try:
            say(f"measuring base {base}")
            old = measure(wt)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT,
                           capture_output=True)  # fmt: skip
    say("measuring this checkout")
    new = measure(ROOT)
    end = machine()
    so, sn = summary(old), summary(new)
    data = {
        "benchmark": "tree_stage",
        "command": "python benchmarks/tree_stage.py " + base,
        "base_commit": base,
        "base": {"summary": so, "warmup_cpu_s": old["warmup_cpu_s"], "trees": old["groups"]},
        "current": {"summary": sn, "warmup_cpu_s": new["warmup_cpu_s"], "trees": new["groups"]},
        "ratio_ms_per_apple": {g: sn[g]["ms_per_apple"] / so[g]["ms_per_apple"] for g in so},
        "machine_start": start,
        "machine_end": end,
        "load_note": load_note(start, end),
    }
    lines = [
        "# The per-tree stage: CPU time per apple, this commit against an earlier one",
        "",
        f"Command: `{data['command']}`. Robot `ur5-lift`, default parameters, one process "
        "per checkout, trees planned one after another, `time.process_time` per tree "
        "after one uncounted warm-up tree; each tree planned 3 times, the least CPU time counted.",
        "",
        "| trees | apples | base ms/apple | now ms/apple | now / base | base zones | now zones "
        "| base unreachable | now unreachable |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for g in so:
        lines.append(
            f"| {g} ({so[g]['trees']}) | {so[g]['apples']} | {so[g]['ms_per_apple']:.2f} | "
            f"{sn[g]['ms_per_apple']:.2f} | {data['ratio_ms_per_apple'][g]:.2f} | "
            f"{so[g]['zones']} | {sn[g]['zones']} | {so[g]['unreachable']} | "
            f"{sn[g]['unreachable']} |"
        )
    lines += [
        "",
        f"Warm-up tree (not counted): base {old['warmup_cpu_s']:.2f} s CPU, now "
        f"{new['warmup_cpu_s']:.2f} s CPU (first use of the compiled kernels in a process).",
        "",
        "- " + data["load_note"],
        "",
    ]
    write_results("tree_stage", data, "\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
