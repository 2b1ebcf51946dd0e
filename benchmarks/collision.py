"""What the collision-aware layer costs and changes, tree by tree.

Each world (the catalog's single trees and the demo orchard) is planned with
the full pipeline (``orchard.plan.pipeline.plan_world``, robot ``ur5-lift``,
default ``PlanParams``: cover zoning, beta = 2 * reach = 1.7 m, 1 robot), in
this process (LocalEngine(1)) so that every tree's planning time is its own. Per tree:

- straight checks (every move the lazy zone tour asked for is first tried
  straight), the share of them blocked, OMPL calls, infeasible moves;
- planning time of the per-tree stage, zone centres moved out of wood;
- zones beyond the zoning: plan zones minus ``fit_zones(...).k`` of each side
  (same apples, beta, method and seed as the tree stage); orphan zones add to
  it, zones emptied by reach reassignment or dropped as unreachable subtract;
- unreachable apples by reason;
- the straight-line underestimate: the same final tours costed with straight
  endpoint-to-endpoint lengths versus the real (detour) move lengths.

A tree whose planning raises an OrchardError is recorded as failed (all its
apples unreachable, see _common.TimedEngine). Every plan is then written to a
temporary folder and re-checked by the independent validator
(orchard.validate.validate_plan).

Run: python benchmarks/collision.py
Writes benchmarks/results/collision.md and collision.json.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections import Counter
from dataclasses import replace
from typing import Any

import numpy as np
from _common import TimedEngine, load_note, machine, say, write_results

from orchard.collision import CapsuleChecker
from orchard.collision.reach import approach_ends
from orchard.engine import LocalEngine
from orchard.fleet import Robot, load_robot
from orchard.output import write_plan
from orchard.params import PlanParams
from orchard.plan.metrics import candidate_bound
from orchard.plan.pipeline import plan_world
from orchard.plan.results import Plan, TreePlan
from orchard.plan.tasks import layout_of, run_task, tree_tasks
from orchard.plan.tree_stage import reach_oracle, tree_seed
from orchard.reach.approach import arm_sweep
from orchard.reach.sides import tree_sides
from orchard.validate import validate_plan
from orchard.world import load_world
from orchard.world.tree import World
from orchard.zones import fit_zones

WORLDS = ("paper-tree", "tall-spindle-tree", "fruiting-wall-tree", "wide-tree", "demo")
ROBOT = "ur5-lift"
TINY = 2  # a zone picking at most this many apples counts as tiny


def zoning_k(world: World, plan: Plan) -> dict[str, dict[str, int]]:
    """k of fit_zones per tree side, exactly as the tree stage calls it."""
    layout = layout_of(world)
    params = plan.params
    out: dict[str, dict[str, int]] = {}
    for tree in world.trees:
        if tree.n_apples == 0:
            continue
        seed = tree_seed(params.seed, tree.id)
        out[tree.id] = {}
        for side in tree_sides(tree, layout, plan.robot, params.move_margin_m):
            z = fit_zones(tree.apple_xyz[side.apples], plan.beta_m, params.zoning, seed=seed)
            out[tree.id][side.name] = z.k
    return out


def move_lengths(tp: TreePlan) -> dict[str, Any]:
    """Straight versus real lengths of the tree's final side tours."""
    straight = real = inner_straight = inner_real = 0.0
    detours = 0
    worst = 1.0
    for side in tp.sides:
        for k, move in enumerate(side.moves):
            s = float(np.linalg.norm(move.path[-1] - move.path[0]))
            straight += s
            real += move.length_m
            if 0 < k < len(side.moves) - 1:
                inner_straight += s
                inner_real += move.length_m
            detours += move.status == "detour"
            if s > 1e-9:
                worst = max(worst, move.length_m / s)
    return {
        "tour_moves": sum(len(s.moves) for s in tp.sides),
        "tour_detours": detours,
        "straight_m": straight,
        "real_m": real,
        "underestimate_pct": 100.0 * (real - straight) / straight if straight > 0 else 0.0,
        "zone_to_zone_straight_m": inner_straight,
        "zone_to_zone_real_m": inner_real,
        "zone_to_zone_underestimate_pct": (
            100.0 * (inner_real - inner_straight) / inner_straight if inner_straight > 0 else 0.0
        ),
        "worst_move_ratio": worst,
    }


def tree_row(world: World, tp: TreePlan, ks: dict[str, int], seconds: float) -> dict[str, Any]:
    st = tp.stats
    plan_zones = {s.side: len(s.zones) for s in tp.sides}
    k = sum(ks.values())
    n_apples = next(t.n_apples for t in world.trees if t.id == tp.tree)
    return {
        "world": world.name,
        "tree": tp.tree,
        "apples": n_apples,
        "sides": len(ks),
        "plan_seconds": seconds,
        "zones": len(tp.zones),
        "zoning_k": k,
        "zoning_k_by_side": ks,
        "plan_zones_by_side": plan_zones,
        "zones_beyond_zoning": len(tp.zones) - k,
        "tiny_zones": sum(len(z.picks) <= TINY for z in tp.zones),
        "zones_lower_bound": tp.zones_lower_bound,
        "candidate_lp_bound": tp.zones_candidate_lp_bound,
        "candidate_bound": candidate_bound(tp),
        "straight_checks": st.straight_checks,
        "blocked_moves": st.blocked_moves,
        "blocked_share": st.blocked_moves / st.straight_checks if st.straight_checks else 0.0,
        "ompl_calls": st.ompl_calls,
        "infeasible_moves": st.infeasible_moves,
        "centers_moved": st.centers_moved,
        "zones_split": st.zones_split,
        "apples_reassigned": st.apples_reassigned,
        "unreachable": len(tp.unreachable),
        "unreachable_reasons": dict(Counter(r for _, r in tp.unreachable)),
        **move_lengths(tp),
    }


def pick_centres(tp: TreePlan) -> dict[int, tuple[float, ...]]:
    """Per picked apple: the centre of the zone that picks it."""
    return {j: tuple(np.round(z.center, 9)) for z in tp.zones for j in z.picks}


def grazing(tp: TreePlan, task: Any, robot: Robot) -> set[int]:
    """Apples whose approach in ``tp``, swept as ``robot`` checks it, passes closer to the
    wood than ``robot``'s arm clearance (numpy reference distances to the capsules)."""
    _, stop_m = arm_sweep(robot.arm_radius_m, robot.arm_clearance_m, task.params.stem_allowance_m)
    wood = CapsuleChecker(task.wood.p0, task.wood.p1, task.wood.radius_m, sphere_radius_m=0.0)
    tree, out = task.tree, set()
    for z in tp.zones:
        for j in z.picks:
            end = approach_ends(z.center[None], tree.apple_xyz[j][None],
                                tree.apple_radius_m[j : j + 1], stop_m)[0]  # fmt: skip
            if wood.clearance(z.center, end) - robot.arm_radius_m < robot.arm_clearance_m:
                out.add(int(j))
    return out


def without_arm_clearance(robot: Robot) -> dict[str, tuple[TreePlan, set[int]]]:
    """Each tree planned by the arm keeping no clearance (the arm model of the planner
    before ``[arm] clearance_m``), with the apples whose approach in that plan comes
    within ``robot``'s clearance of the wood: what the clearance costs."""
    bare = replace(robot, arm_clearance_m=0.0)
    out: dict[str, tuple[TreePlan, set[int]]] = {}
    for name in WORLDS:
        for task in tree_tasks(load_world(name), bare, PlanParams(fleet=1)):
            tp = run_task(task)
            out[f"{name}/{tp.tree}"] = (tp, grazing(tp, task, robot))
    return out


ILP_NODES = 2000  # HiGHS branch-and-bound nodes per question of candidate_optimum
ILP_SAFETY_S = 120.0  # a time limit only as a safety valve; the node limit is the budget


def candidate_optimum(task: Any, tp: TreePlan) -> dict[str, Any]:
    """What the ILP proves about the tree's cover over its own candidates.

    The tree's coverage is rebuilt as the tree stage builds it (same oracle, sides,
    candidates; its LP value is checked against the plan's). Then, from the LP bound
    rounded up, HiGHS's ILP is asked for a cover of at most ``t`` sets for ``t`` = the
    bound, the bound + 1, ... below the plan's zones: each proof that none exists
    raises the bound to ``t + 1``; a cover found or a question left open (node
    budget) stops. ``bound``: no cover from these candidates needs fewer zones (a
    certificate over the candidates, like the LP bound, only stronger); ``proven``:
    it reached the plan's zone count (the plan's cover is optimal over them)."""
    from scipy.sparse import csr_matrix

    from orchard.collision import FclScene
    from orchard.reach.cover import _distinct_sets, tree_coverage
    from orchard.zones.setcover import exact_cover, lp_bound

    wood, robot = task.wood, task.robot
    scene = FclScene(
        wood.p0, wood.p1, wood.radius_m,
        mesh_vertices=wood.vertices if len(wood.faces) else None,
        mesh_faces=wood.faces if len(wood.faces) else None,
        sphere_radius_m=robot.swept_radius_m,
    )  # fmt: skip
    oracle = reach_oracle(wood, scene, robot, task.params)
    sides = tree_sides(task.tree, task.layout, robot, task.params.move_margin_m)
    xyz, radius = task.tree.apple_xyz, task.tree.apple_radius_m
    c = tree_coverage(oracle, sides, xyz, radius, task.beta_m / 2.0)
    cols = np.flatnonzero(c.cov.any(axis=0))
    rows = _distinct_sets(c, cols)
    mat = csr_matrix(c.cov[np.ix_(rows, cols)].astype(np.float64))
    lp = lp_bound(mat, fast=True)
    assert abs(lp.value - tp.zones_candidate_lp_bound) < 1e-9, "not the stage's candidates"
    zones, bound = len(tp.zones), candidate_bound(tp)
    t0, found = time.perf_counter(), None
    while bound < zones:
        sol = exact_cover(mat, bound + 1, lp, node_limit=ILP_NODES, time_limit_s=ILP_SAFETY_S,
                          max_ilp_sets=len(rows))  # fmt: skip
        if sol.rows is not None:
            found = len(sol.rows)
            break
        if not sol.optimal:
            break
        bound += 1
    return {
        "candidate_optimum_bound": bound,
        "candidate_optimum_proven": bound >= zones,
        "candidate_smaller_cover": found,
        "candidate_sets": len(rows),
        "candidate_ilp_s": time.perf_counter() - t0,
    }


def validate(plan: Plan) -> list[str]:
    with tempfile.TemporaryDirectory(prefix="orchard-bench-") as tmp:
        out = write_plan(plan, f"{tmp}/plan")
        return [str(f) for f in validate_plan(out)]


def _ilp_cell(r: dict[str, Any]) -> str:
    if r["candidate_smaller_cover"] is not None:
        return f"cover of {r['candidate_smaller_cover']} found"
    if r["candidate_optimum_proven"]:
        return f"{r['candidate_optimum_bound']} (= zones)"
    return f"{r['candidate_optimum_bound']} ?"


def markdown(data: dict[str, Any]) -> str:
    lines = [
        "# Collision-aware planning, per tree",
        "",
        f"Command: `{data['command']}` (total {data['total_s']:.0f} s). Full pipeline "
        "(`plan_world`), robot `ur5-lift`, default parameters (cover zoning, beta 1.7 m, "
        f"OMPL budget {data['params']['ompl_budget_checks']} checks), 1 robot, trees planned "
        "one after another in one process.",
        "",
        "Columns: apples; zones planned / zoning k (sum over sides of `fit_zones(...).k`) / "
        "certified obstacle-free lower bound (apples pairwise farther than beta; with the "
        "default zoning taken over the whole tree, because a zone may pick apples on both "
        "sides of the row line); cand. LP = LP bound of the reach-aware cover over its "
        "candidate shoulder positions (no cover from those candidates needs fewer zones; "
        "not a bound over all of space), then in brackets the same rounded up (a zone "
        "count is whole; `zones_candidate_bound`); cand. ILP = that rounded-up bound raised by "
        "HiGHS's ILP over the same candidates, by one for each proof that no cover of that "
        f"size exists (`candidate_optimum`, run by this benchmark only, {ILP_NODES} nodes "
        "per question): no cover from them needs fewer zones; '= zones' when the bound "
        "reaches the planned zones (the plan's cover is optimal over its candidates), '?' "
        "when the node budget left the next question open; straight checks = moves the lazy tour "
        "evaluated, "
        "each tried "
        "straight first; blocked = share of them the shoulder sweep found blocked (each then "
        "an OMPL call); infeasible = no path within the budget; moved = zone centres slid out "
        "of wood; beyond = zones beyond the zoning (orphan zones for apples whose arm path "
        "was blocked, minus zones emptied); tiny = zones picking at most 2 apples; "
        "unreach = apples left unpicked; underestimate = "
        "how much longer the real shoulder path of the final tours is than the same tours "
        "costed straight (all moves incl. the legs to and from the aisle access point; in "
        "brackets zone-to-zone moves only); worst = largest real/straight ratio of one move.",
        "",
        "| world | tree | apples | zones / k / bound | cand. LP | cand. ILP | checks | blocked "
        "| OMPL | infeasible "
        "| moved | beyond | tiny | unreach | time | underestimate | worst |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["trees"]:
        lines.append(
            f"| {r['world']} | {r['tree']} | {r['apples']} | {r['zones']} / {r['zoning_k']} / "
            f"{r['zones_lower_bound']} | {r['candidate_lp_bound']:.1f} ({r['candidate_bound']}) | "
            f"{_ilp_cell(r)} | {r['straight_checks']} | "
            f"{100 * r['blocked_share']:.0f} % | {r['ompl_calls']} | {r['infeasible_moves']} | "
            f"{r['centers_moved']} | {r['zones_beyond_zoning']:+d} | {r['tiny_zones']} | "
            f"{r['unreachable']} | "
            f"{r['plan_seconds']:.1f} s | {r['underestimate_pct']:.1f} % "
            f"({r['zone_to_zone_underestimate_pct']:.1f} %) | {r['worst_move_ratio']:.2f} |"
        )
    t = data["totals"]
    lines += [
        f"| all | {t['trees']} trees | {t['apples']} | {t['zones']} / {t['zoning_k']} / "
        f"{t['zones_lower_bound']} | {t['candidate_lp_bound']:.1f} ({t['candidate_bound']}) | "
        f"{t['candidate_optimum_bound']} | {t['straight_checks']} | "
        f"{100 * t['blocked_share']:.0f} % | {t['ompl_calls']} | {t['infeasible_moves']} | "
        f"{t['centers_moved']} | {t['zones_beyond_zoning']:+d} | {t['tiny_zones']} | "
        f"{t['unreachable']} | "
        f"{t['plan_seconds']:.1f} s | {t['underestimate_pct']:.1f} % "
        f"({t['zone_to_zone_underestimate_pct']:.1f} %) | {t['worst_move_ratio']:.2f} |",
        "",
        "Zones / sum of candidate LP bounds: "
        f"{t['zones'] / max(t['candidate_lp_bound'], 1e-9):.2f}; / the same rounded up per "
        f"tree: {t['zones'] / max(t['candidate_bound'], 1):.3f}; / the sum of the ILP's "
        f"bounds: {t['zones'] / max(t['candidate_optimum_bound'], 1):.3f}. The ILP proves the "
        f"planned cover optimal over its candidates on {t['candidate_optimum_proven']} of "
        f"{t['trees']} trees ({t['candidate_ilp_s']:.0f} s of HiGHS in all; not part of "
        "planning): there the gap to the LP bound is the LP's own (integrality), not the "
        "cover's, and only other candidates could need fewer zones.",
        "",
        f"What the arm's clearance ({data['arm_clearance_m']} m, `[arm] clearance_m`) costs: "
        "the same trees planned with no clearance (the arm model before it) need "
        f"{t['zones_no_arm_clearance']} zones and leave {t['unreachable_no_arm_clearance']} "
        f"apples unreachable, against {t['zones']} and {t['unreachable']} with it. Without "
        f"it, {t['apples_grazing_without_clearance']} approaches pass closer to a branch "
        f"than the clearance; with it, {t['apples_moved_by_clearance']} of those apples are "
        f"picked from another zone centre and {t['apples_lost_to_clearance']} are "
        "unreachable. Per tree (zones without / with): "
        + ", ".join(
            f"{r['world']} {r['tree']} {r['zones_no_arm_clearance']} / {r['zones']}"
            for r in data["trees"]
        )
        + ".",
        "",
        "Per world (whole plan):",
        "",
        "| world | trees | apples | zones | shoulder m | makespan | plan time | fleet stage "
        "| failed trees | validator findings |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for w in data["worlds"]:
        lines.append(
            f"| {w['world']} | {w['trees']} | {w['apples']} | {w['zones']} | "
            f"{w['shoulder_m']:.2f} | {w['makespan_s']:.0f} s | {w['total_s']:.1f} s | "
            f"{w['fleet_stage_s']:.2f} s | {len(w['failed_trees'])} | {len(w['findings'])} |"
        )
    reasons: Counter[str] = Counter()
    for r in data["trees"]:
        reasons.update(r["unreachable_reasons"])
    lines += [
        "",
        "Unreachable apples by reason: "
        + ("; ".join(f'{n} x "{why}"' for why, n in reasons.most_common()) or "none")
        + ".",
        "",
        "- " + data["load_note"],
        "",
    ]
    return "\n".join(lines)


def totals(rows: list[dict[str, Any]]) -> dict[str, Any]:
    keys = (
        "apples", "zones", "zoning_k", "zones_lower_bound", "candidate_lp_bound",
        "candidate_bound", "candidate_optimum_bound", "candidate_optimum_proven",
        "candidate_ilp_s", "straight_checks", "blocked_moves",
        "ompl_calls", "infeasible_moves", "centers_moved", "zones_beyond_zoning", "tiny_zones",
        "unreachable", "zones_no_arm_clearance", "unreachable_no_arm_clearance",
        "apples_grazing_without_clearance", "apples_moved_by_clearance",
        "apples_lost_to_clearance", "plan_seconds",
        "straight_m", "real_m", "zone_to_zone_straight_m", "zone_to_zone_real_m",
    )  # fmt: skip
    t: dict[str, Any] = {k: sum(r[k] for r in rows) for k in keys}
    t["trees"] = len(rows)
    t["blocked_share"] = t["blocked_moves"] / t["straight_checks"] if t["straight_checks"] else 0
    t["underestimate_pct"] = 100.0 * (t["real_m"] - t["straight_m"]) / t["straight_m"]
    zs, zr = t["zone_to_zone_straight_m"], t["zone_to_zone_real_m"]
    t["zone_to_zone_underestimate_pct"] = 100.0 * (zr - zs) / zs if zs > 0 else 0.0
    t["worst_move_ratio"] = max(r["worst_move_ratio"] for r in rows)
    return t


def main() -> int:
    start = machine()
    t_all = time.perf_counter()
    robot = load_robot(ROBOT)
    params = PlanParams(fleet=1)
    rows: list[dict[str, Any]] = []
    worlds: list[dict[str, Any]] = []
    planned: dict[str, TreePlan] = {}
    for name in WORLDS:
        world = load_world(name)
        say(f"{name}: {len(world.trees)} trees, {world.n_apples} apples")
        engine = TimedEngine(LocalEngine(1), label=lambda task: f"tree {task.tree.id}")
        t0 = time.perf_counter()
        plan = plan_world(world, robot, params, engine=engine)
        total = time.perf_counter() - t0
        ks = zoning_k(world, plan)
        # plan_trees returns trees in task order; one task per tree with apples
        seconds = [engine.seconds[i] for i in range(len(plan.trees))]
        rows += [
            tree_row(world, tp, ks[tp.tree], s) for tp, s in zip(plan.trees, seconds, strict=True)
        ]
        planned.update({f"{name}/{tp.tree}": tp for tp in plan.trees})
        tasks = tree_tasks(world, robot, params)
        for task, tp, r in zip(tasks, plan.trees, rows[-len(plan.trees) :], strict=True):
            say(f"{name} {tp.tree}: the ILP over its candidates ...")
            r.update(candidate_optimum(task, tp))
        findings = validate(plan)
        m = plan.metrics
        worlds.append(
            {
                "world": name,
                "trees": len(world.trees),
                "apples": world.n_apples,
                "zones": m.zones,
                "shoulder_m": m.shoulder_m,
                "makespan_s": m.makespan_s,
                "total_s": total,
                "fleet_stage_s": total - sum(engine.seconds.values()),
                "findings": findings,
                "failed_trees": engine.errors,
            }
        )
        say(f"{name}: {total:.1f} s, {m.zones} zones, {len(findings)} validator findings")
    say("the same trees with no arm clearance ...")
    bare = without_arm_clearance(robot)
    for r in rows:
        key = f"{r['world']}/{r['tree']}"
        (b, close), careful = bare[key], planned[key]
        r["zones_no_arm_clearance"] = len(b.zones)
        r["unreachable_no_arm_clearance"] = len(b.unreachable)
        before, after = pick_centres(b), pick_centres(careful)
        r["apples_grazing_without_clearance"] = len(close)
        r["apples_moved_by_clearance"] = sum(
            1 for j in close if j in after and after[j] != before[j]
        )
        r["apples_lost_to_clearance"] = sum(1 for j in close if j not in after)
    end = machine()
    data = {
        "benchmark": "collision",
        "arm_clearance_m": robot.arm_clearance_m,
        "command": "python benchmarks/collision.py",
        "robot": ROBOT,
        "params": {
            "zoning": params.zoning,
            "beta_m": robot.beta_m,
            "seed": params.seed,
            "ompl_budget_checks": params.ompl_budget_checks,
            "fleet": params.fleet,
        },
        "trees": rows,
        "totals": totals(rows),
        "worlds": worlds,
        "machine_start": start,
        "machine_end": end,
        "load_note": load_note(start, end),
        "total_s": time.perf_counter() - t_all,
    }
    write_results("collision", data, markdown(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
