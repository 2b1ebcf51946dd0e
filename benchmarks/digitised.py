"""A digitised hedge row from files, as a user's scan would arrive: planned and validated.

A made-up 24 m hedge row is written to files the way digitised rows come: apples as
a CSV (centimetres, with id and label columns beside x, y, z and a diameter), the wood
(posts every metre, three trellis wires) as a mesh. Two copies of it are planned with
``orchard plan WORLD.toml`` and checked with ``orchard validate``, each in a fresh
process:

- ``local``: a local frame, the ground at z = 0;
- ``map``: the same row in map coordinates (a UTM-like easting and northing, 512 km and
  5,412 km from the origin) with z as an elevation (the ground 250 m above sea level),
  given to orchard with ``ground_z``; the mesh as OBJ text (a float32 PLY that far out
  would hold the wood only to the nearest 0.5 m);
- ``map, turned``: that row running 23.5 degrees from east (a row in map coordinates
  seldom runs along an axis): planned in its rows' frame;
- ``map, 10 % slope``: the map row on a hillside, rising 10 % from west to east (2.4 m
  over 24 m), its apples and posts with it: planned on the ground its posts' feet
  show (``ground = "auto"``), and again on a flat ground (``ground = "flat"``), which
  leaves the upper apples of its high end out of the lift's reach.

All but the flat-ground case must pick every apple and validate clean; the zones may
differ by a few (the candidate lattice is anchored in absolute coordinates).
"crossings" counts, from ``plan.json`` alone, the moves whose path crosses the row's
line between its ends (in the rows' frame when the plan gives one).

Run: python benchmarks/digitised.py [--length-m 24] [--apples 1400]
Writes benchmarks/results/digitised.md and digitised.json.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from _common import load_note, machine, say, write_results

from orchard.world.frame import RowFrame

OFFSET_M = np.array([512_345.0, 5_412_345.0, 250.0])  # easting, northing, ground elevation
TURNED_DEG = 23.5  # the turned case's row direction, anticlockwise from east
SLOPE = 0.10  # the hillside case's rise along the row
WIRES_Z_M = (0.8, 1.6, 2.4)
POST_RADIUS_M = 0.05
WIRE_RADIUS_M = 0.004
SEED = 11


def row_geometry(length_m: float, n_apples: int) -> tuple[np.ndarray, np.ndarray, trimesh.Trimesh]:
    """Apple centres and diameters (metres) along a hedge, and its posts and wires."""
    rng = np.random.default_rng(SEED)
    parts = []
    for x in np.arange(0.0, length_m + 1e-9, 1.0):
        post = trimesh.creation.cylinder(radius=POST_RADIUS_M, height=3.0, sections=12)
        post.apply_translation([x, 0.0, 1.5])
        parts.append(post)
    for z in WIRES_Z_M:
        wire = trimesh.creation.cylinder(radius=WIRE_RADIUS_M, height=length_m, sections=6)
        wire.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
        wire.apply_translation([length_m / 2.0, 0.0, z])
        parts.append(wire)
    wood = trimesh.util.concatenate(parts)
    apples = []
    while len(apples) < n_apples:
        p = np.array(
            [rng.uniform(0.2, length_m - 0.2), rng.normal(0.0, 0.18), rng.uniform(0.5, 3.0)]
        )
        near_post = abs(p[0] - round(p[0])) < 0.12 and abs(p[1]) < 0.12
        near_wire = abs(p[1]) < 0.06 and min(abs(p[2] - z) for z in WIRES_Z_M) < 0.06
        if not (near_post or near_wire):
            apples.append(p)
    diameters = rng.uniform(0.065, 0.085, n_apples)
    return np.array(apples), diameters, wood


def sloped(
    xyz: np.ndarray, wood: trimesh.Trimesh, slope: float
) -> tuple[np.ndarray, trimesh.Trimesh]:
    """The row on ground rising ``slope`` along x: every point raised by ``slope * x``."""
    up = xyz.copy()
    up[:, 2] += slope * up[:, 0]
    v = wood.vertices.copy()
    v[:, 2] += slope * v[:, 0]
    return up, trimesh.Trimesh(v, wood.faces, process=False)


def write_case(folder: Path, xyz: np.ndarray, diam: np.ndarray, wood: trimesh.Trimesh,
               offset: np.ndarray, degrees: float = 0.0, top: str = "") -> Path:  # fmt: skip
    """The row turned by ``degrees`` about z and moved by ``offset`` (metres), written in
    centimetres; its world TOML (``top``: lines at its top level)."""
    folder.mkdir(parents=True)
    cm = (RowFrame(degrees).to_world(xyz) + offset) * 100.0
    lines = ["id;label;X;Y;Z;diameter_cm"]
    lines += [
        f"{i + 1};{'ripe' if i % 3 else 'green'};{p[0]:.2f};{p[1]:.2f};{p[2]:.2f};{100 * d:.2f}"
        for i, (p, d) in enumerate(zip(cm, diam, strict=True))
    ]
    (folder / "apples.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    v = (RowFrame(degrees).to_world(wood.vertices) + offset) * 100.0
    obj = [f"v {a:.3f} {b:.3f} {c:.3f}" for a, b, c in v]
    obj += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in wood.faces]
    (folder / "wood.obj").write_text("\n".join(obj) + "\n", encoding="utf-8")
    toml = folder / "row.toml"
    toml.write_text(
        f'name = "hedge-{folder.name}"\n{top}[tree]\napples_csv = "apples.csv"\n'
        f'wood_mesh = "wood.obj"\nunits = "cm"\nground_z = {100 * offset[2]:.1f}\n',
        encoding="utf-8",
    )
    return toml


def run(argv: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "orchard.cli", *argv], capture_output=True, text=True
    )
    wall = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        raise SystemExit(f"orchard {' '.join(argv)} failed: {done.stderr.strip()}")
    return wall, done.stdout + done.stderr


def crossings(plan: dict[str, Any]) -> int:
    """Moves whose path crosses the row's line between its ends, in the rows' frame."""
    given = plan["world"].get("row_frame")
    frame = RowFrame(0.0) if given is None else RowFrame(given["heading_deg"], given["origin_xy"])
    (row,) = plan["world"]["rows"]
    n = 0
    for robot in plan["robots"]:
        for step in robot["route"]:
            p = frame.to_frame(np.asarray(step["move"]["path"], dtype=np.float64).reshape(-1, 3))
            y = p[:, 1] - row["y_m"]
            k = np.flatnonzero(y[:-1] * y[1:] < 0)
            x = p[k, 0] + y[k] / (y[k] - y[k + 1]) * (p[k + 1, 0] - p[k, 0])
            n += int(np.any((x >= row["x_start_m"]) & (x <= row["x_end_m"])))
    return n


def case(name: str, toml: Path, out: Path) -> dict[str, Any]:
    say(f"{name}: orchard plan ...")
    plan_s, _ = run(["plan", str(toml), "--out", str(out), "--quiet"])
    plan_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    val_s, text = run(["validate", str(out)])
    plan = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    m = plan["metrics"]
    header = (out / "obstacles.ply").read_bytes()[:400].decode("latin-1")
    return {
        "case": name,
        "apples": plan["world"]["apples"],
        "zones": m["zones"],
        "candidate_bound": m.get("zones_candidate_bound"),
        "unreachable": m["unreachable"],
        "plan_s": round(plan_s, 1),
        "validate_s": round(val_s, 1),
        "peak_mb_so_far": round(plan_mb),
        "valid": "plan is valid" in text,
        "obstacle_precision": "double" if "property double x" in header else "float",
        "first_apple": plan["apples"][0]["xyz"],
        "row_frame_deg": plan["world"].get("row_frame", {}).get("heading_deg"),
        "ground": plan["world"].get("ground", {}).get("source", "flat"),
        "crossings": crossings(plan),
        "moves": sum(len(r["route"]) for r in plan["robots"]),
    }


def markdown(rows: list[dict[str, Any]], args: argparse.Namespace, start: dict[str, Any],
             end: dict[str, Any]) -> str:  # fmt: skip
    lines = [
        "# A digitised hedge row from files",
        "",
        f"Command: `python benchmarks/digitised.py --length-m {args.length_m:g} --apples "
        f"{args.apples}`. A made-up {args.length_m:g} m hedge row (posts every metre, three "
        "trellis wires, as an OBJ mesh in centimetres; apples as a CSV in centimetres with id "
        "and label columns and a diameter), planned by `orchard plan ROW.toml` (robot "
        "`ur5-lift`, default parameters) and checked by `orchard validate`, each a fresh "
        "process. 'map': the same row 512 km east and 5,412 km north of the origin with z as "
        "an elevation (ground 250 m up, given as `ground_z`); 'map, turned': that row "
        f"running {TURNED_DEG:g} degrees from east; 'map, {100 * SLOPE:g} % slope': the map "
        "row on a hillside rising that much west to east, planned on the ground its posts' "
        'feet show (default `ground = "auto"`), and on a flat ground (`ground = "flat"`). '
        "Ground: the ground the plan stood on. Rows' frame: the heading orchard planned "
        "the row in (- for along x). Crossings: moves whose path crosses the row's line "
        "between its ends, of all moves. Peak MB: the largest child process so far "
        "(`getrusage`).",
        "",
        "| case | apples | zones | candidate bound | unreachable | ground | rows' frame | "
        "crossings | plan | validate | peak MB | valid | obstacle file | "
        "first apple (plan coordinates) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        xyz = ", ".join(f"{v:.2f}" for v in r["first_apple"])
        frame = "-" if r["row_frame_deg"] is None else f"{r['row_frame_deg']:.1f} deg"
        lines.append(
            f"| {r['case']} | {r['apples']} | {r['zones']} | {r['candidate_bound']} | "
            f"{r['unreachable']} | {r['ground']} | {frame} | {r['crossings']} of {r['moves']} | "
            f"{r['plan_s']} s | {r['validate_s']} s | "
            f"{r['peak_mb_so_far']} | {'yes' if r['valid'] else 'NO'} | "
            f"{r['obstacle_precision']} | ({xyz}) |"
        )
    lines += ["", f"- {load_note(start, end)}", ""]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--length-m", type=float, default=24.0)
    ap.add_argument("--apples", type=int, default=1400)
    args = ap.parse_args()
    xyz, diam, wood = row_geometry(args.length_m, args.apples)
    start = machine()
    rows = []
    with tempfile.TemporaryDirectory(prefix="orchard-digitised-") as tmp:
        up_xyz, up_wood = sloped(xyz, wood, SLOPE)
        hill = f"map, {100 * SLOPE:g} % slope"
        cases = (
            ("local", xyz, wood, np.zeros(3), 0.0, ""),
            ("map", xyz, wood, OFFSET_M, 0.0, ""),
            ("map, turned", xyz, wood, OFFSET_M, TURNED_DEG, ""),
            (hill, up_xyz, up_wood, OFFSET_M, 0.0, ""),
            (f"{hill}, flat ground", up_xyz, up_wood, OFFSET_M, 0.0, 'ground = "flat"\n'),
        )
        for name, pts, mesh, offset, degrees, top in cases:
            folder = Path(tmp) / name.replace(", ", "-").replace(" ", "-").replace("%", "pc")
            toml = write_case(folder, pts, diam, mesh, offset, degrees, top)
            rows.append(case(name, toml, Path(tmp) / f"{toml.parent.name}-out"))
            say(f"  {rows[-1]['zones']} zones, {rows[-1]['unreachable']} unreachable, "
                f"valid {rows[-1]['valid']}")  # fmt: skip
    end = machine()
    write_results("digitised", {"rows": rows, "machine": start}, markdown(rows, args, start, end))
    must = [r for r in rows if not r["case"].endswith("flat ground")]
    return 0 if all(r["valid"] and r["unreachable"] == 0 for r in must) else 1


if __name__ == "__main__":
    raise SystemExit(main())
