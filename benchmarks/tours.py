"""Benchmark orchard.tours.solve_tour against Held-Karp (n <= 12) and LKH-3 (elkai).

Instances: apple tours (uniform points in a ball of radius 0.85 m, n = 5..60) and zone
tours (uniform points in a 5 m x 1 m x 4 m box and in a 30 m x 4 m planar strip,
n = 10..200), 5 seeds each, three modes: closed cycle, open path with free ends, open
path with fixed start and end. Our solver runs with its default effort (seed 0).

LKH-3 is a yardstick only (non-commercial licence; never imported by orchard/). It gets
an integer matrix scaled so the longest edge is 1e5, open paths via a dummy node (cost
0 to allowed ends, a bound above any feasible path to the others), RUNS = 10; its tour
is then measured on the float matrix. For n > EXACT_MAX_NODES our heuristic also runs
at effort 200 (``PlanParams.tour_effort``'s default, the budget the tree stage passes).
Run: python benchmarks/tours.py
"""

from __future__ import annotations

import json
import platform
import subprocess
import time
from pathlib import Path

import elkai
import numpy as np

from orchard.tours import default_effort, solve_tour, tour_length
from orchard.tours.exact import EXACT_MAX_NODES
from orchard.tours.heuristic import heuristic_order

OUT = Path(__file__).parent / "results"
SEEDS = range(5)
FAMILIES = {
    "apple-ball": [5, 8, 12, 13, 20, 40, 60],
    "zone-box": [10, 20, 50, 100, 200],
    "zone-strip": [10, 20, 50, 100, 200],
}
MODES = {"closed": (True, None, None), "open": (False, None, None), "fixed": (False, 0, 1)}


def points(family: str, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng([n, seed, list(FAMILIES).index(family)])
    if family == "apple-ball":
        v = rng.normal(size=(n, 3))
        v /= np.linalg.norm(v, axis=1)[:, None]
        return v * (0.85 * rng.random(n) ** (1 / 3))[:, None]
    if family == "zone-box":
        return rng.random((n, 3)) * [5.0, 1.0, 4.0]
    xz = rng.random((n, 2)) * [30.0, 4.0]
    return np.stack([xz[:, 0], np.zeros(n), xz[:, 1]], axis=1)


def lkh(d: np.ndarray, closed: bool, start: int | None, end: int | None, bound: float):
    """LKH-3 tour (as our order convention) and its wall time."""
    n = d.shape[0]
    scale = 1e5 / d.max()
    if closed:
        m = np.rint(d * scale)
    else:
        big = np.ceil(bound * scale) + 1 if start is not None or end is not None else 0
        m = np.zeros((n + 1, n + 1))
        m[:n, :n] = np.rint(d * scale)
        m[n, :n] = m[:n, n] = big
        for v in (start, end):
            if v is not None:
                m[n, v] = m[v, n] = 0
        if start is None and end is None:
            m[n, :n] = m[:n, n] = 0
    t0 = time.perf_counter()
    raw = elkai.DistanceMatrix(m.astype(np.int64).tolist()).solve_tsp(runs=10)[:-1]
    dt = time.perf_counter() - t0
    cyc = list(raw)
    if closed:
        k = cyc.index(0 if start is None else start)
        return np.array(cyc[k:] + cyc[:k]), dt
    k = cyc.index(n)
    seq = cyc[k + 1 :] + cyc[:k]
    if start is not None and seq[0] != start:
        seq.reverse()
    assert start is None or seq[0] == start, seq
    assert end is None or seq[-1] == end, seq
    return np.array(seq), dt


PLAN_EFFORT = 200
"""``PlanParams.tour_effort`` default."""


def main() -> None:
    load_start = _uptime()
    warm = points("zone-box", 20, 0)
    warm_d = np.linalg.norm(warm[:, None] - warm[None, :], axis=2)
    for closed, start, end in MODES.values():  # compile / load the kernels outside timing
        solve_tour(warm_d, start=start, end=end, closed=closed)
    records = []
    for family, sizes in FAMILIES.items():
        for n in sizes:
            for mode, (closed, start, end) in MODES.items():
                for seed in SEEDS:
                    xyz = points(family, n, seed)
                    d = np.linalg.norm(xyz[:, None] - xyz[None, :], axis=2)
                    solve_tour(d[:4, :4])  # warm caches outside the timing
                    t0, c0 = time.perf_counter(), time.process_time()
                    ours = solve_tour(d, start=start, end=end, closed=closed, seed=0)
                    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                    ls_only = heuristic_order(
                        d, start=start, end=end, closed=closed, seed=0, effort=0
                    )
                    ref_order, lkh_s = lkh(d, closed, start, end, ours.length)
                    plan = solve_tour(
                        d, start=start, end=end, closed=closed, seed=0, effort=PLAN_EFFORT
                    )
                    ref = tour_length(d, ref_order, closed=closed)
                    rec = {
                        "family": family,
                        "n": n,
                        "mode": mode,
                        "seed": seed,
                        "effort": default_effort(n),
                        "ours_length": ours.length,
                        "ours_proved_optimal": ours.proved_optimal,
                        "ours_wall_s": wall,
                        "ours_cpu_s": cpu,
                        "ls_only_length": tour_length(d, ls_only, closed=closed),
                        "lkh_length": ref,
                        "lkh_wall_s": lkh_s,
                        "gap_vs_lkh_pct": 100 * (ours.length / ref - 1),
                        "plan_effort_length": plan.length,
                        "plan_effort_gap_vs_lkh_pct": 100 * (plan.length / ref - 1),
                    }
                    if n <= EXACT_MAX_NODES:
                        # solve_tour ran Held-Karp; measure the heuristic alone against it.
                        rec["exact_length"] = ours.length
                        h = heuristic_order(
                            d, start=start, end=end, closed=closed, seed=0, effort=default_effort(n)
                        )
                        rec["heuristic_length"] = tour_length(d, h, closed=closed)
                    records.append(rec)
                print(summary_line(records[-len(SEEDS) :]), flush=True)
    write(records, load_start, _uptime())


def _uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def summarise(group: list[dict]) -> dict:
    gaps = np.array([r["gap_vs_lkh_pct"] for r in group])
    ls_gaps = np.array([100 * (r["ls_only_length"] / r["lkh_length"] - 1) for r in group])
    exact = [r for r in group if "exact_length" in r]
    heur_gaps = [100 * (r["heuristic_length"] / r["exact_length"] - 1) for r in exact]
    lkh_vs_exact = [100 * (r["lkh_length"] / r["exact_length"] - 1) for r in exact]
    return {
        "family": group[0]["family"],
        "n": group[0]["n"],
        "mode": group[0]["mode"],
        "runs": len(group),
        "effort": group[0]["effort"],
        "exact": all(r["ours_proved_optimal"] for r in group),
        "gap_mean_pct": float(gaps.mean()),
        "gap_max_pct": float(gaps.max()),
        "plan_effort_gap_mean_pct": float(
            np.mean([r["plan_effort_gap_vs_lkh_pct"] for r in group])
        ),
        "plan_effort_gap_max_pct": float(np.max([r["plan_effort_gap_vs_lkh_pct"] for r in group])),
        "matched_lkh": int((gaps < 1e-6).sum()),
        "ls_only_gap_mean_pct": float(ls_gaps.mean()),
        "wall_mean_ms": 1e3 * float(np.mean([r["ours_wall_s"] for r in group])),
        "wall_max_ms": 1e3 * float(np.max([r["ours_wall_s"] for r in group])),
        "cpu_mean_ms": 1e3 * float(np.mean([r["ours_cpu_s"] for r in group])),
        "cpu_max_ms": 1e3 * float(np.max([r["ours_cpu_s"] for r in group])),
        "lkh_wall_mean_ms": 1e3 * float(np.mean([r["lkh_wall_s"] for r in group])),
        "heuristic_vs_exact_max_pct": max(heur_gaps) if heur_gaps else None,
        "lkh_vs_exact_max_pct": max(lkh_vs_exact) if lkh_vs_exact else None,
    }


def summary_line(group: list[dict]) -> str:
    s = summarise(group)
    return (
        f"{s['family']:10s} n={s['n']:3d} {s['mode']:6s} gap mean {s['gap_mean_pct']:6.3f}% "
        f"max {s['gap_max_pct']:6.3f}% matched {s['matched_lkh']}/{s['runs']} "
        f"wall {s['wall_mean_ms']:7.1f} ms (max {s['wall_max_ms']:7.1f}) "
        f"cpu {s['cpu_mean_ms']:7.1f}"
    )


def write(records: list[dict], load_start: str, load_end: str) -> None:
    groups: dict[tuple, list[dict]] = {}
    for r in records:
        groups.setdefault((r["family"], r["n"], r["mode"]), []).append(r)
    table = [summarise(g) for g in groups.values()]
    meta = {
        "command": "python benchmarks/tours.py",
        "python": platform.python_version(),
        "machine": platform.machine(),
        "elkai_runs": 10,
        "seeds": list(SEEDS),
        "plan_effort": PLAN_EFFORT,
        "uptime_start": load_start,
        "uptime_end": load_end,
    }
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "tours.json").write_text(
        json.dumps({"meta": meta, "summary": table, "records": records}, indent=1) + "\n"
    )

    def pct(x: float | None) -> str:
        return "-" if x is None else f"{round(x, 3) + 0.0:.3f}"

    lines = [
        "# Tours: orchard.tours.solve_tour vs Held-Karp and LKH-3 (elkai)",
        "",
        f"Command: `{meta['command']}` (Python {meta['python']}, {meta['machine']}, shared",
        "2-core machine with other jobs running: CPU time = process time of the call, the",
        "fairer measure here; wall time is inflated by the load).",
        f"Load: start `{load_start}`; end `{load_end}`.",
        "Gap = our length / LKH-3 length - 1 (LKH-3 via elkai, RUNS = 10, integer matrix",
        f"scaled to 1e5, measured on the float matrix). n <= {EXACT_MAX_NODES} is solved by "
        "Held-Karp",
        "(proved optimal); for those sizes the heuristic alone (default effort) is also run",
        "and compared with the exact optimum. Effort = default kicks, max(50, 2n). `LS only`",
        "= the heuristic with no kicks (construction + 3-opt local search). `effort 200` =",
        f"the same solver at effort {PLAN_EFFORT} (`PlanParams.tour_effort`), gap to LKH-3.",
        "Modes: closed cycle; open path, free ends; open path, fixed start and end.",
        "",
        "| family | n | mode | effort | exact | gap mean % | gap max % | = LKH | LS only gap % "
        "| effort 200 gap mean % | effort 200 gap max % "
        "| heuristic vs exact, max % | LKH vs exact, max % | CPU ms mean | CPU ms max "
        "| wall ms mean | LKH wall ms |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in table:
        hx, lx = s["heuristic_vs_exact_max_pct"], s["lkh_vs_exact_max_pct"]
        lines.append(
            f"| {s['family']} | {s['n']} | {s['mode']} | {s['effort']} | "
            f"{'yes' if s['exact'] else 'no'} | "
            f"{pct(s['gap_mean_pct'])} | {pct(s['gap_max_pct'])} | "
            f"{s['matched_lkh']}/{s['runs']} | {pct(s['ls_only_gap_mean_pct'])} | "
            f"{pct(s['plan_effort_gap_mean_pct'])} | {pct(s['plan_effort_gap_max_pct'])} | "
            f"{pct(hx)} | {pct(lx)} | "
            f"{s['cpu_mean_ms']:.1f} | {s['cpu_max_ms']:.1f} | {s['wall_mean_ms']:.1f} | "
            f"{s['lkh_wall_mean_ms']:.1f} |"
        )
    (OUT / "tours.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
