"""The HOPP paper's experiment on orchard's paper-tree, obstacle-free like the paper.

For beta = 1.75 and 2.2 (model units; metres here) on the 349-apple procedural
paper-tree:

- ``hopp`` zoning (HK + distance-constrained k-means) and the default ``cover``
  zoning (orchard.zones.fit_zones): zones, shoulder moves (k - 1 along the open
  zone path), shoulder path (open Hamiltonian path over the zone centres,
  orchard.tours.tour_of_points), arm path (sum over zones of the open
  apple-to-apple path through its apples; also the closed arm tour
  shoulder -> apples -> shoulder that the pipeline uses), the certified lower
  bound on zones and whether it is proved;
- Method 2 (orchard.tours.method2_runs, 30 seeded start apples): zone changes,
  sum of centre-to-centre distances at zone changes, walk length; mean and
  sample standard deviation, counted against the cover zones and against the
  hopp zones.

Asserts that cover needs no more zones than hopp at both betas (exit 1 if not).

Run: python benchmarks/paper_table.py
Writes benchmarks/results/paper_table.md and paper_table.json.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from typing import Any

import numpy as np
from _common import load_note, machine, say, write_results

from orchard.fleet import load_robot
from orchard.params import PlanParams
from orchard.plan.tasks import run_task, tree_tasks
from orchard.tours import method2_runs, tour_of_points
from orchard.world import load_world
from orchard.world.tree import World
from orchard.zones import Zoning, fit_zones

BETAS = (1.75, 2.2)
N_RUNS = 30
SEED = 0
PAPER: dict[float, dict[str, float]] = {
    1.75: {"zones": 16, "moves": 15, "m2_moves": 42.73, "zone_path": 36.49, "m2_path": 111.80},
    2.2: {"zones": 9, "moves": 8, "m2_moves": 33.90, "zone_path": 23.51, "m2_path": 111.93},
}


def zoning_row(xyz: np.ndarray, beta: float, method: str) -> tuple[Zoning, dict[str, Any]]:
    t0 = time.perf_counter()
    z = fit_zones(xyz, beta, method, seed=SEED)
    zoning_s = time.perf_counter() - t0
    path = tour_of_points(z.centers, closed=False, seed=SEED)
    open_arm = closed_arm = 0.0
    for zone in range(z.k):
        pts = xyz[z.members(zone)]
        open_arm += tour_of_points(pts, closed=False, seed=SEED).length
        with_shoulder = np.vstack([z.centers[zone], pts])
        closed_arm += tour_of_points(with_shoulder, start=0, closed=True, seed=SEED).length
    row = {
        "zones": z.k,
        "shoulder_moves": z.k - 1,
        "shoulder_path": path.length,
        "shoulder_path_proved_optimal": path.proved_optimal,
        "arm_path_open": open_arm,
        "arm_tour_from_shoulder": closed_arm,
        "zones_lower_bound": z.lower_bound,
        "lower_bound_proved": z.lower_bound_proved,
        "cover_optimal": z.cover_optimal,
        "max_radius": float(z.radii_m.max()),
        "zoning_s": zoning_s,
        "total_s": time.perf_counter() - t0,
    }
    return z, row


def method2_row(xyz: np.ndarray, z: Zoning) -> dict[str, Any]:
    t0 = time.perf_counter()
    runs = method2_runs(xyz, z.labels, z.centers, n_runs=N_RUNS, seed=SEED)
    moves = np.array([r.zone_changes for r in runs], dtype=np.float64)
    path = np.array([r.shoulder_path_m for r in runs])
    arm = np.array([r.arm_path_m for r in runs])
    return {
        "zones_from": z.method,
        "zones": z.k,
        "runs": N_RUNS,
        "shoulder_moves_mean": float(moves.mean()),
        "shoulder_moves_std": float(moves.std(ddof=1)),
        "shoulder_moves_min": int(moves.min()),
        "shoulder_moves_max": int(moves.max()),
        "shoulder_path_mean": float(path.mean()),
        "shoulder_path_std": float(path.std(ddof=1)),
        "arm_path_mean": float(arm.mean()),
        "arm_path_std": float(arm.std(ddof=1)),
        "total_s": time.perf_counter() - t0,
    }


def wood_row(world: World, beta: float, method: str) -> dict[str, Any]:
    """The tree planned with its wood (the per-tree stage only)."""
    # the paper's betas are arm workspaces: an arm of reach beta/2 (otherwise ur5-lift)
    robot = replace(load_robot("ur5-lift"), reach_m=beta / 2.0)
    params = PlanParams(beta_m=beta, zoning=method, seed=SEED)
    t0 = time.perf_counter()
    tp = run_task(tree_tasks(world, robot, params)[0])
    return {
        "zones": len(tp.zones),
        "unreachable": len(tp.unreachable),
        "zones_lower_bound": tp.zones_lower_bound,
        "candidate_lp_bound": tp.zones_candidate_lp_bound,
        "total_s": time.perf_counter() - t0,
    }


def _f(x: float, nd: int = 2) -> str:
    return f"{x:.{nd}f}"


def markdown(data: dict[str, Any]) -> str:
    lines = [
        "# The HOPP paper's table on orchard's paper-tree",
        "",
        f"Command: `python benchmarks/paper_table.py` (total {data['total_s']:.1f} s).",
        "",
        f"Tree: `{data['tree']}`, {data['apples']} apples, canopy box "
        f"{data['extent_m'][0]:.2f} x {data['extent_m'][1]:.2f} x {data['extent_m'][2]:.2f} m. "
        "Obstacle-free, as in the paper: zoning and tours only, no wood.",
        "**The tree differs from the paper's** (a procedural 349-apple tree, not the "
        "TurboSquid model), so absolute numbers differ; the ratios are what compare.",
        "",
        "Definitions. HOPP rows (`hopp` = HK + distance-constrained k-means as in the paper; "
        "`cover` = orchard's default set-cover zoning): shoulder moves = k - 1 along the "
        "open zone path; shoulder path = shortest open path over the zone centres "
        "(`tour_of_points(closed=False)`, Held-Karp when k <= 12, else seeded 3-opt "
        "local search); arm path = sum over zones of the shortest open apple-to-apple "
        "path through the zone's apples (in brackets: the closed tour shoulder -> "
        "apples -> shoulder that the pipeline plans). Method 2 rows: 30 walks from "
        f"start apples drawn with seed {SEED}; moves = zone changes along the walk, "
        "shoulder path = sum of centre-to-centre distances at those changes, arm path = "
        "walk length; mean +- sample standard deviation. `M2 / cover zones` counts zone "
        "changes against the cover zoning's zones, `M2 / hopp zones` against the hopp "
        "zoning's zones.",
        "",
        "| beta | method | zones | lower bound (proved?) | shoulder moves | shoulder path "
        "| arm path | time |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for b in data["betas"]:
        beta = b["beta"]
        p = PAPER[beta]
        for key in ("hopp", "cover"):
            r = b[key]
            proved = "yes" if r["lower_bound_proved"] else "no"
            opt = "" if r["shoulder_path_proved_optimal"] else " (heuristic)"
            lines.append(
                f"| {beta} | {key} | {r['zones']} | {r['zones_lower_bound']} ({proved}) | "
                f"{r['shoulder_moves']} | {_f(r['shoulder_path'])}{opt} | "
                f"{_f(r['arm_path_open'])} ({_f(r['arm_tour_from_shoulder'])}) | "
                f"{r['total_s']:.2f} s |"
            )
        for key in ("method2_cover", "method2_hopp"):
            r = b[key]
            lines.append(
                f"| {beta} | M2 / {r['zones_from']} zones | ({r['zones']}) | | "
                f"{_f(r['shoulder_moves_mean'])} +- {_f(r['shoulder_moves_std'])} "
                f"[{r['shoulder_moves_min']}-{r['shoulder_moves_max']}] | "
                f"{_f(r['shoulder_path_mean'])} +- {_f(r['shoulder_path_std'])} | "
                f"{_f(r['arm_path_mean'])} +- {_f(r['arm_path_std'])} | {r['total_s']:.2f} s |"
            )
        lines.append(
            f"| {beta} | paper HOPP | {p['zones']:.0f} | | {p['moves']:.0f} | "
            f"{_f(p['zone_path'])} | | |"
        )
        lines.append(
            f"| {beta} | paper Method 2 | | | {_f(p['m2_moves'])} | {_f(p['m2_path'])} | | |"
        )
    lines += [
        "",
        "Zones with wood (the same tree planned with its branches, `plan_tree` with robot "
        "`ur5-lift` given a reach of beta/2; `hopp` is repaired afterwards as before, `cover` is "
        "the reach-aware cover): zones beside the obstacle-free zones of the table above, "
        "the candidate LP bound (over the reach-aware cover's candidate positions only) and "
        "apples left unreachable.",
        "",
        "| beta | obstacle-free hopp | obstacle-free cover | with wood: hopp | with wood: cover "
        "| candidate LP bound | unreachable (hopp / cover) |",
        "|---|---|---|---|---|---|---|",
    ]
    for b in data["betas"]:
        w = b["wood"]
        lines.append(
            f"| {b['beta']} | {b['hopp']['zones']} | {b['cover']['zones']} | "
            f"{w['hopp']['zones']} | {w['cover']['zones']} | "
            f"{w['cover']['candidate_lp_bound']:.1f} | "
            f"{w['hopp']['unreachable']} / {w['cover']['unreachable']} |"
        )
    lines += [
        "",
        "Ratios Method 2 / HOPP (shoulder moves; shoulder path), same zones for both:",
        "",
        "| beta | paper | orchard hopp zones | orchard cover zones |",
        "|---|---|---|---|",
    ]
    for b in data["betas"]:
        r = b["ratios"]
        lines.append(
            f"| {b['beta']} | {_f(r['paper_moves'])}; {_f(r['paper_path'])} | "
            f"{_f(r['hopp_moves'])}; {_f(r['hopp_path'])} | "
            f"{_f(r['cover_moves'])}; {_f(r['cover_path'])} |"
        )
    lines += [
        "",
        "Notes:",
        "",
        f"- Check: cover needs no more zones than hopp at both betas: "
        f"{'passed' if data['cover_not_worse'] else 'FAILED'}.",
        "- The lower bound counts apples pairwise farther than beta apart (each needs its "
        "own zone); `proved` means no larger such set exists, so no method can certify "
        "more from this bound. cover reaching the bound proves its zone count minimal.",
        '- The paper\'s "Method 2 takes 8.72 (20.13) times the harvesting time" multiplies '
        "the move-count ratio by the path-length ratio; with t_shoulder proportional to "
        "distance the shoulder-time ratio is the path-length ratio alone.",
        "- Arm paths: the paper found HOPP and Method 2 close; the Method 2 walk also "
        "contains its inter-zone steps, the HOPP arm path does not.",
        "- " + data["load_note"],
        "",
    ]
    return "\n".join(lines)


def main() -> int:
    start = machine()
    t0 = time.perf_counter()
    world = load_world("paper-tree")
    tree = world.trees[0]
    xyz = np.asarray(tree.apple_xyz)
    box = tree.bounds()
    betas = []
    ok = True
    for beta in BETAS:
        say(f"beta {beta}: hopp zoning ...")
        zh, hopp = zoning_row(xyz, beta, "hopp")
        say(f"beta {beta}: hopp {hopp['zones']} zones; cover zoning ...")
        zc, cover = zoning_row(xyz, beta, "cover")
        say(f"beta {beta}: cover {cover['zones']} zones; Method 2 x {N_RUNS} x 2 ...")
        m2c, m2h = method2_row(xyz, zc), method2_row(xyz, zh)
        p = PAPER[beta]
        ratios = {
            "paper_moves": p["m2_moves"] / p["moves"],
            "paper_path": p["m2_path"] / p["zone_path"],
            "hopp_moves": m2h["shoulder_moves_mean"] / max(hopp["shoulder_moves"], 1),
            "hopp_path": m2h["shoulder_path_mean"] / max(hopp["shoulder_path"], 1e-12),
            "cover_moves": m2c["shoulder_moves_mean"] / max(cover["shoulder_moves"], 1),
            "cover_path": m2c["shoulder_path_mean"] / max(cover["shoulder_path"], 1e-12),
        }
        if cover["zones"] > hopp["zones"]:
            ok = False
            say(f"FAIL: beta {beta}: cover {cover['zones']} zones > hopp {hopp['zones']}")
        say(f"beta {beta}: with wood ...")
        wood = {m: wood_row(world, beta, m) for m in ("hopp", "cover")}
        betas.append(
            {
                "beta": beta,
                "wood": wood,
                "hopp": hopp,
                "cover": cover,
                "method2_cover": m2c,
                "method2_hopp": m2h,
                "paper": p,
                "ratios": ratios,
            }
        )
    end = machine()
    data = {
        "benchmark": "paper_table",
        "command": "python benchmarks/paper_table.py",
        "tree": world.name,
        "apples": int(tree.n_apples),
        "extent_m": [float(v) for v in box[1] - box[0]],
        "seed": SEED,
        "betas": betas,
        "cover_not_worse": ok,
        "machine_start": start,
        "machine_end": end,
        "load_note": load_note(start, end),
        "total_s": time.perf_counter() - t0,
    }
    write_results("paper_table", data, markdown(data))
    if not ok:
        say("cover zoning needs more zones than hopp: see above")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
