"""Fleet split benchmark: orchard.fleet.split_work against OR-Tools and PyVRP.

The same flat problem for both: every zone is a work unit with a service time
drawn uniformly from 20-120 s (seeded), placed at its tree (trees 1 m apart in
rows 3.5 m apart, x jittered by +-0.4 m), served from the aisle on its side;
robots start at their own headland depots (orchard.fleet.headland_depots) and
drive at 1 m/s on the aisle network (orchard.fleet.drive_lengths). Both plans are
scored by the same code: makespan of the routes without waits, and makespan after
orchard's safety scheduler has inserted waits (2 m, both sides of a tree never at
once; for OR-Tools and the nearest-depot split the best of m + 1 priorities).
OR-Tools: min-max via SetGlobalSpanCostCoefficient, service time in the time
dimension, open routes (a shared dummy end), guided local search, 90 s limit,
warm start from a nearest-depot split ordered nearest-neighbour.

PyVRP: open routes, min-max via bisection on a route-duration limit (see
solve_pyvrp), the same 90 s.

Run: python benchmarks/fleet.py [--quick] [--limit S]
Writes benchmarks/results/fleet.md and fleet.json (about 30 min at 90 s per solve).
python benchmarks/fleet.py --orchard-only times orchard's split alone on every size
(seconds) and writes benchmarks/results/fleet_orchard.md and fleet_orchard.json.
OR-Tools and PyVRP are benchmark-only dependencies (pip extra "bench"); orchard
itself never imports them.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from ortools.constraint_solver import pywrapcp, routing_enums_pb2

from orchard.fleet import (
    AisleLayout,
    AislePoint,
    WorkUnit,
    find_conflicts,
    headland_depots,
    schedule_routes,
    split_work,
)
from orchard.fleet.bounds import fleet_lower_bound
from orchard.fleet.schedule import unconstrained_finish
from orchard.fleet.travel import drive_lengths
from orchard.fleet.work import UnitArrays

SPEED_M_S = 1.0
SAFETY_M = 2.0
TIME_LIMIT_S = 90
PYVRP_STEPS = 6  # bisection solves sharing TIME_LIMIT_S
SCALE = 10  # OR-Tools works in integer tenths of a second
RESULTS = Path(__file__).resolve().parent / "results"


def orchard_problem(
    n_rows: int, n_trees: int, per_side: int, seed: int
) -> tuple[AisleLayout, list[WorkUnit]]:
    rng = np.random.default_rng(seed)
    layout = AisleLayout(n_rows, 0.0, 3.5, 0.0, float(n_trees - 1), 6.0)
    units = []
    for r in range(n_rows):
        for t in range(n_trees):
            for side in ("south", "north"):
                for z in range(per_side):
                    x = float(np.clip(t + rng.uniform(-0.4, 0.4), 0.0, n_trees - 1))
                    units.append(
                        WorkUnit(
                            f"r{r}t{t}:{side}:z{z}",
                            f"r{r}t{t}",
                            layout.side_aisle(r, side),
                            x,
                            float(rng.uniform(20.0, 120.0)),
                        )
                    )
    return layout, units


def nearest_depot_split(arrays: UnitArrays, depots: tuple, layout: AisleLayout) -> list[list[int]]:
    """Each unit to the robot with the nearest depot, then nearest-neighbour order."""
    d_a = np.array([d.aisle for d in depots])
    d_x = np.array([d.x_m for d in depots])
    to_depot = drive_lengths(layout, arrays.aisle[:, None], arrays.x_m[:, None], d_a, d_x)
    owner = to_depot.argmin(axis=1)
    routes = []
    for r, depot in enumerate(depots):
        left = list(np.flatnonzero(owner == r))
        here_a, here_x, route = depot.aisle, depot.x_m, []
        while left:
            d = drive_lengths(layout, here_a, here_x, arrays.aisle[left], arrays.x_m[left])
            k = int(np.argmin(d))
            u = left.pop(k)
            route.append(int(u))
            here_a, here_x = arrays.aisle[u], arrays.x_m[u]
        routes.append(route)
    return routes


def solve_ortools(
    arrays: UnitArrays,
    depots: tuple[AislePoint, ...],
    layout: AisleLayout,
    warm: list[list[int]],
    limit_s: float = TIME_LIMIT_S,
) -> tuple[list[list[int]] | None, float, float, float]:
    """Routes (unit indices), build and solve wall seconds, CPU seconds of both."""
    t0, c0 = time.perf_counter(), time.process_time()
    n, m = len(arrays), len(depots)
    a = np.r_[arrays.aisle, [d.aisle for d in depots]]
    x = np.r_[arrays.x_m, [d.x_m for d in depots]]
    drive_s = drive_lengths(layout, a[:, None], x[:, None], a[None, :], x[None, :]) / SPEED_M_S
    service = np.r_[arrays.service_s, np.zeros(m)]
    transit = np.zeros((n + m + 1, n + m + 1), dtype=np.int64)
    transit[: n + m, : n + m] = np.rint(SCALE * (drive_s + service[:, None]))
    transit[: n + m, n + m] = np.rint(SCALE * service)  # to the dummy end: finish the unit
    manager = pywrapcp.RoutingIndexManager(n + m + 1, m, list(range(n, n + m)), [n + m] * m)
    routing = pywrapcp.RoutingModel(manager)
    callback = routing.RegisterTransitMatrix(transit.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(callback)
    horizon = int(transit[:n, :].max(axis=1).sum() + transit[n:, :].max()) + 1
    routing.AddDimension(callback, 0, horizon, True, "time")
    routing.GetDimensionOrDie("time").SetGlobalSpanCostCoefficient(100)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.seconds = int(limit_s)
    routing.CloseModelWithParameters(params)
    initial = routing.ReadAssignmentFromRoutes(warm, True)
    build_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    solution = routing.SolveFromAssignmentWithParameters(initial, params)
    solve_s = time.perf_counter() - t1
    cpu_s = time.process_time() - c0
    if solution is None:
        return None, build_s, solve_s, cpu_s
    routes = []
    for v in range(m):
        index, route = routing.Start(v), []
        index = solution.Value(routing.NextVar(index))
        while not routing.IsEnd(index):
            route.append(manager.IndexToNode(index))
            index = solution.Value(routing.NextVar(index))
        routes.append(route)
    return routes, build_s, solve_s, cpu_s


def solve_pyvrp(
    arrays: UnitArrays,
    depots: tuple[AislePoint, ...],
    layout: AisleLayout,
    lower_s: float,
    upper_s: float,
    limit_s: float,
) -> tuple[list[list[int]] | None, float, float, int]:
    """PyVRP (hybrid genetic search) for min-max: open routes (a shared end depot
    reached at no cost), each robot's route duration (drives + service) limited to T,
    total drive minimised; bisection on T between ``lower_s`` and ``upper_s``, the
    time limit shared evenly over BISECTION_STEPS solves. Routes of the smallest
    feasible T, wall and CPU seconds, solves run."""
    import pyvrp
    from pyvrp.stop import MaxRuntime

    t0, c0 = time.perf_counter(), time.process_time()
    n, m = len(arrays), len(depots)
    a = np.r_[[d.aisle for d in depots], arrays.aisle]
    x = np.r_[[d.x_m for d in depots], arrays.x_m]
    drive = np.rint(
        SCALE * drive_lengths(layout, a[:, None], x[:, None], a[None, :], x[None, :]) / SPEED_M_S
    ).astype(np.int64)
    size = m + 1 + n  # start depots, the shared end, the units
    matrix = np.zeros((size, size), dtype=np.int64)
    idx = np.r_[np.arange(m), np.arange(m + 1, size)]
    matrix[np.ix_(idx, idx)] = drive
    matrix[m, :] = matrix.max() * 10  # nothing leaves the end depot
    matrix[:, m] = 0
    np.fill_diagonal(matrix, 0)
    xy = layout.xy(a, x)
    locations = [pyvrp.Location(float(px), float(py)) for px, py in xy[:m]]
    locations.append(pyvrp.Location(0.0, 0.0))
    locations += [pyvrp.Location(float(px), float(py)) for px, py in xy[m:]]
    service = np.rint(SCALE * arrays.service_s).astype(np.int64)
    clients = [pyvrp.Client(m + 1 + i, service_duration=int(service[i])) for i in range(n)]
    depot_list = [pyvrp.Depot(j) for j in range(m + 1)]

    def data(limit: int) -> pyvrp.ProblemData:
        vehicles = [
            pyvrp.VehicleType(1, start_depot=j, end_depot=m, shift_duration=limit) for j in range(m)
        ]
        return pyvrp.ProblemData(locations, clients, depot_list, vehicles, [matrix], [matrix])

    def routes_of(solution: pyvrp.Solution) -> list[list[int]]:
        out: list[list[int]] = [[] for _ in range(m)]
        for route in solution.routes():
            # a client activity's idx is the client's index (= the unit's)
            out[route.vehicle_type()] = [int(act.idx) for act in route if act.is_client()]
        return out

    per_solve = limit_s / PYVRP_STEPS
    lo, hi = int(SCALE * lower_s), int(SCALE * upper_s)
    best, solves = None, 0
    for _ in range(PYVRP_STEPS):
        limit = hi if best is None else (lo + hi) // 2
        result = pyvrp.solve(data(limit), stop=MaxRuntime(per_solve), seed=1, display=False)
        solves += 1
        if result.is_feasible():
            best, hi = routes_of(result.best), limit
        elif best is None:
            hi = 2 * hi
        else:
            lo = limit
    return best, time.perf_counter() - t0, time.process_time() - c0, solves


def score(
    routes: Sequence[Sequence[int]],
    units: list[WorkUnit],
    arrays: UnitArrays,
    depots: tuple[AislePoint, ...],
    layout: AisleLayout,
) -> dict[str, float]:
    """Makespan without waits, and the best makespan with safety waits over the
    scheduler's default priority and every "robot r first" priority."""
    raw = unconstrained_finish(routes, arrays, depots, layout, SPEED_M_S)
    default = list(np.lexsort((np.arange(len(raw)), -raw)))
    orders = [default] + [[r] + [q for q in default if q != r] for r in range(len(raw))]
    best = np.inf
    for priority in orders:
        timed = schedule_routes(
            routes, units, depots, layout, SPEED_M_S, safety_distance_m=SAFETY_M, priority=priority
        )
        assert not find_conflicts(timed, SAFETY_M)
        best = min(best, max(t.finish_s for t in timed))
    return {
        "makespan_no_waits_s": round(float(raw.max()), 1),
        "makespan_with_waits_s": round(float(best), 1),
    }


def run_case(
    n_rows: int,
    n_trees: int,
    per_side: int,
    m: int,
    ortools: bool,
    limit_s: float = TIME_LIMIT_S,
    others: bool = True,
) -> dict:
    """One size: orchard's split, then (``others``) the nearest-depot split and
    (``ortools``) OR-Tools and PyVRP."""
    layout, units = orchard_problem(n_rows, n_trees, per_side, seed=1)
    depots = headland_depots(layout, m)
    arrays = UnitArrays.of(units, layout)
    t0, c0 = time.perf_counter(), time.process_time()
    plan = split_work(units, depots, layout, SPEED_M_S, safety_distance_m=SAFETY_M, seed=0)
    ours_s, ours_cpu_s = time.perf_counter() - t0, time.process_time() - c0
    assert sorted(u for r in plan.routes for u in r) == list(range(len(units)))
    assert not find_conflicts(plan.timelines, SAFETY_M)
    raw = unconstrained_finish(plan.routes, arrays, depots, layout, SPEED_M_S)
    bound = fleet_lower_bound(arrays, depots, layout, SPEED_M_S, SAFETY_M)
    case = {
        "zones": len(units),
        "robots": m,
        "rows": n_rows,
        "trees_per_row": n_trees,
        "lower_bound_s": round(bound.value_s, 1),
        "old_lower_bound_s": round(bound.old_s, 1),
        "service_only_bound_s": round(float(arrays.service_s.sum()) / m, 1),
        "orchard": {
            "makespan_no_waits_s": round(float(raw.max()), 1),
            "makespan_with_waits_s": round(plan.makespan_s, 1),
            "wall_s": round(ours_s, 2),
            "cpu_s": round(ours_cpu_s, 2),
            "efficiency": round(bound.value_s / plan.makespan_s, 4),
            "old_efficiency": round(bound.old_s / plan.makespan_s, 4),
        },
    }
    if not others:
        print(json.dumps(case), flush=True)
        return case
    t0 = time.perf_counter()
    warm = nearest_depot_split(arrays, depots, layout)
    case["nearest_depot"] = {
        **score(warm, units, arrays, depots, layout),
        "wall_s": round(time.perf_counter() - t0, 2),
    }
    if ortools:
        starts = {"ortools": warm, "ortools_from_orchard": [list(r) for r in plan.routes]}
        for key, start in starts.items():
            routes, build_s, solve_s, cpu_s = solve_ortools(arrays, depots, layout, start, limit_s)
            entry: dict = {"build_s": round(build_s, 2), "solve_s": round(solve_s, 2)}
            entry["cpu_s"] = round(cpu_s, 2)
            entry["wall_s"] = round(build_s + solve_s, 2)
            if routes is None:
                entry["status"] = "no solution"
            else:
                assert sorted(u for r in routes for u in r) == list(range(len(units)))
                entry.update(score(routes, units, arrays, depots, layout))
            case[key] = entry
        routes, wall_s, cpu_s, solves = solve_pyvrp(
            arrays, depots, layout, bound.value_s, float(raw.max()) * 1.5, limit_s
        )
        entry = {"wall_s": round(wall_s, 2), "cpu_s": round(cpu_s, 2), "solves": solves}
        if routes is None:
            entry["status"] = "no solution"
        else:
            assert sorted(u for r in routes for u in r) == list(range(len(units)))
            entry.update(score(routes, units, arrays, depots, layout))
        case["pyvrp"] = entry
    print(json.dumps(case), flush=True)
    return case


def write_markdown(out: dict, path: Path) -> None:
    cases, load = out["cases"], out["load_average_1min_start_end"]

    def cell(entry: dict | None) -> str:
        if entry is None:
            return "not run"
        if "makespan_with_waits_s" not in entry:
            return entry.get("status", "-")
        return (
            f"{entry['makespan_with_waits_s']:,.0f} s ({entry['makespan_no_waits_s']:,.0f} s)"
            f" in {entry['wall_s']:.2f} s"
            + (f" ({entry['cpu_s']:.2f} s CPU)" if "cpu_s" in entry else "")
        )

    lines = [
        "# Fleet split: orchard vs OR-Tools and PyVRP",
        "",
        "Command: `python benchmarks/fleet.py` (machine: "
        f"{platform.machine()}, {platform.python_version()}, 2 cores shared).",
        "",
        "Orchard rows 3.5 m apart, trees 1 m apart, zones at their trees with service times",
        "U(20, 120) s (seed 1), robots at `headland_depots`, 1 m/s on the aisle network.",
        "Each cell: makespan after safety waits (2 m; both sides of one tree never at once),",
        "in brackets the same routes without waits, then wall time (and CPU time).",
        "OR-Tools: global span cost, open routes, guided local search, "
        f"{out['limit_s']:g} s limit,",
        "warm start from the nearest-depot split. Its routes (and the nearest-depot split's)",
        "get orchard's safety waits under the best of m + 1 robot priorities; orchard's own",
        "cell is split_work's output as is. The last column starts OR-Tools from orchard's",
        "routes (same model, same limit). PyVRP: open routes (a shared end depot at no",
        f"cost), route duration limited to T, total drive minimised, bisection on T in "
        f"{PYVRP_STEPS} solves sharing the {out['limit_s']:g} s limit. Lower bound: the certified",
        "`orchard.fleet.bounds.fleet_lower_bound` (safety rules included, docs/fleet.md); in",
        "brackets the old bound without them (service, nearest-depot and entering drives).",
        "",
        "| block | zones / robots | bound (old) | orchard split_work | efficiency (old) "
        "| OR-Tools span cost | PyVRP min-max | nearest-depot + NN "
        "| OR-Tools warm-started from orchard |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in cases:
        ours = c["orchard"]
        lines.append(
            f"| {c['rows']}x{c['trees_per_row']} | {c['zones']:,} / {c['robots']} "
            f"| {c['lower_bound_s']:,.0f} s ({c.get('old_lower_bound_s', 0):,.0f} s) "
            f"| {cell(ours)} | {ours['efficiency']:.3f} ({ours.get('old_efficiency', 0):.3f}) "
            f"| {cell(c.get('ortools'))} | {cell(c.get('pyvrp'))} | {cell(c['nearest_depot'])} "
            f"| {cell(c.get('ortools_from_orchard'))} |"
        )
    lines += ["", "Orchard against the best of OR-Tools and PyVRP:", ""]
    for c in cases:
        ours = c["orchard"]
        others = [c[k] for k in ("ortools", "pyvrp") if "makespan_with_waits_s" in c.get(k, {})]
        if others:
            other = min(others, key=lambda e: e["makespan_with_waits_s"])
            lines.append(
                f"- {c['zones']:,} / {c['robots']}: makespan "
                f"{ours['makespan_with_waits_s'] / other['makespan_with_waits_s']:.3f} "
                "x the best's "
                f"(no waits: {ours['makespan_no_waits_s'] / other['makespan_no_waits_s']:.3f} x) "
                f"in {ours['wall_s'] / other['wall_s']:.3f} x its wall time."
            )
    lines += [
        "",
        "Efficiency (lower bound / makespan with waits) of orchard's plans: "
        + ", ".join(f"{c['zones']}/{c['robots']}: {c['orchard']['efficiency']:.3f}" for c in cases)
        + ".",
        "",
        f"Peak resident memory of the benchmark process: {out['peak_rss_mb']} MB. Load average",
        f"(1 min) at start and end: {load[0]:.1f}, {load[1]:.1f} (other jobs share the 2 cores,",
        "so wall times are upper bounds).",
        "OR-Tools under a time limit is not repeatable run to run; orchard's plans are.",
        *([] if out.get("complete", True) else ["", "**Partial run**: not every case ran."]),
        "",
    ]
    path.write_text("\n".join(lines), encoding="utf-8")


def write_orchard_markdown(out: dict, path: Path) -> None:
    """The orchard-only run: bound, makespan, efficiency and time per size."""
    load = out["load_average_1min_start_end"]
    lines = [
        "# Fleet split: orchard alone",
        "",
        "Command: `python benchmarks/fleet.py --orchard-only`",
        f"(machine: {platform.machine()}, {platform.python_version()}, 2 cores shared).",
        "The sizes and problems of `fleet.md`; orchard's split only (no OR-Tools, PyVRP or",
        "nearest-depot split), to check its time and makespan after a change without the",
        "30-minute run.",
        "",
        "| block | zones / robots | bound (old) | makespan (no waits) | efficiency (old) "
        "| wall | CPU |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in out["cases"]:
        ours = c["orchard"]
        lines.append(
            f"| {c['rows']}x{c['trees_per_row']} | {c['zones']:,} / {c['robots']} "
            f"| {c['lower_bound_s']:,.0f} s ({c['old_lower_bound_s']:,.0f} s) "
            f"| {ours['makespan_with_waits_s']:,.0f} s ({ours['makespan_no_waits_s']:,.0f} s) "
            f"| {ours['efficiency']:.3f} ({ours['old_efficiency']:.3f}) "
            f"| {ours['wall_s']:.2f} s | {ours['cpu_s']:.2f} s |"
        )
    lines += [
        "",
        f"Load average (1 min) at start and end: {load[0]:.1f}, {load[1]:.1f} (other jobs",
        "share the 2 cores, so wall times are upper bounds; CPU time is this process's).",
        "",
    ]
    path.write_text("\n".join(lines), encoding="utf-8")


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the two smallest cases only")
    parser.add_argument("--limit", type=float, default=TIME_LIMIT_S, help="solver time limit (s)")
    parser.add_argument(
        "--markdown-only", action="store_true", help="re-render fleet.md from fleet.json"
    )
    parser.add_argument(
        "--orchard-only",
        action="store_true",
        help="orchard's split alone on every size (fleet_orchard.md), in seconds",
    )
    args = parser.parse_args()
    if args.markdown_only:
        out = json.loads((RESULTS / "fleet.json").read_text(encoding="utf-8"))
        write_markdown(out, RESULTS / "fleet.md")
        return
    # (rows, trees per row, zones per side, robots): the small blocks of the issue, then
    # the sizes of the earlier runs
    small = [(1, 2, 4, 2), (1, 4, 4, 2), (1, 4, 4, 4), (1, 8, 4, 2), (2, 8, 4, 4)]
    grid = [*small, (4, 30, 4, 8), (4, 25, 1, 4), (4, 25, 1, 8), (10, 50, 2, 4), (10, 50, 2, 8)]
    if args.quick:
        grid = grid[:2]
    jobs = [(g, True) for g in grid]
    if not args.quick:
        jobs.insert(0, ((8, 30, 4, 16), False))  # 1,920 zones, 16 robots: orchard only
        jobs.insert(1, ((25, 50, 2, 16), False))  # 5,000 zones: orchard only
    RESULTS.mkdir(exist_ok=True)
    load = [os.getloadavg()[0]]
    if args.orchard_only:
        sizes = sorted((g for g, _ in jobs), key=lambda g: (g[0] * g[1] * g[2], g[3]))
        done = [run_case(*g, ortools=False, others=False) for g in sizes]
        out = {
            "command": "python benchmarks/fleet.py --orchard-only",
            "load_average_1min_start_end": [round(load[0], 2), round(os.getloadavg()[0], 2)],
            "cases": done,
        }
        (RESULTS / "fleet_orchard.json").write_text(
            json.dumps(out, indent=2) + "\n", encoding="utf-8"
        )
        write_orchard_markdown(out, RESULTS / "fleet_orchard.md")
        return
    cases: list[dict] = []
    for g, solvers in jobs:  # results written after every case, so a cut run keeps them
        cases.append(run_case(*g, ortools=solvers, limit_s=args.limit))
        out = {
            "command": "python benchmarks/fleet.py"
            + (f" --limit {args.limit:g}" if args.limit != TIME_LIMIT_S else ""),
            "limit_s": args.limit,
            "load_average_1min_start_end": [round(load[0], 2), round(os.getloadavg()[0], 2)],
            "peak_rss_mb": round(peak_mb()),
            "complete": len(cases) == len(jobs),
            "cases": sorted(cases, key=lambda c: (c["zones"], c["robots"])),
        }
        (RESULTS / "fleet.json").write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
        write_markdown(out, RESULTS / "fleet.md")


if __name__ == "__main__":
    main()
