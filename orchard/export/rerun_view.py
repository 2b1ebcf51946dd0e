"""A plan as a Rerun recording, on a timeline ``plan`` in plan seconds.

Entities (``docs/export.md``); everything under ``world/`` is in metres, z up:

- ``world/wood``: the obstacle mesh (static; simplified when large, see
  :mod:`orchard.export.display_mesh`);
- ``world/zones``: zone centres coloured by the robot that works them (static, ids as labels);
- ``world/apples/<tree>/<zone>``: the apples of a zone still on the tree, one point batch
  per zone re-sent after each pick (so a 295-tree block is ~1,400 entities, not one per
  apple); ``world/unreachable``: apples no zone picks;
- ``world/past/picked``, ``world/past/missing``: a continuation plan's ``done`` apples,
  greyed out (static);
- ``world/robots/<robot>/{route, shoulder, base, arm}``: the route (static; detours red,
  drives grey), the shoulder (yellow while waiting), the base (a box on the ground), the
  arm (shoulder to tip) over time;
- ``progress/<robot>``: apples picked so far (scalar plot); ``log``: step starts and waits.

Needs ``rerun-sdk`` (``pip install 'orchard[view]'``), imported only here. Rerun's row
ids carry wall time, so two recordings of one plan hold the same data but not the same
bytes.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from orchard.export import style
from orchard.export.display_mesh import DisplayMesh, read_display_mesh
from orchard.export.extras import require
from orchard.export.target import check_target, write_file
from orchard.export.timeline import PlanTimeline, RobotTimeline, at, read_timeline, sample_times
from orchard.plan_reader import PLAN_FILE

APPLICATION_ID = "orchard"
TIMELINE = "plan"
SAMPLE_S = 1.0
PLAYBACK_SPEED = 60.0  # the viewer plays a minute of the plan per second
MAX_WOOD_FACES = 400_000


def _rr() -> Any:
    return require("rerun", "view")


def _times(rr: Any, t_s: np.ndarray) -> list[Any]:
    return [rr.TimeColumn(TIMELINE, duration=np.asarray(t_s, dtype=np.float64))]


def _static(rr: Any, rec: Any, tl: PlanTimeline, wood: DisplayMesh) -> None:
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True, strict=True)
    if len(wood.faces):
        import trimesh

        normals = trimesh.Trimesh(wood.vertices, wood.faces, process=False).vertex_normals
        mesh = rr.Mesh3D(
            vertex_positions=wood.vertices,
            triangle_indices=wood.faces,
            vertex_normals=np.asarray(normals),
            albedo_factor=style.WOOD,
        )
        rec.log("world/wood", mesh, static=True, strict=True)
    worker = {s.zone: k for k, r in enumerate(tl.robots) for s in r.steps}
    if tl.zones:
        rec.log(
            "world/zones",
            rr.Points3D(
                [z.center for z in tl.zones],
                radii=0.04,
                colors=[
                    style.robot_color(worker[z.id]) if z.id in worker else style.ZONE
                    for z in tl.zones
                ],
                labels=[z.id for z in tl.zones],
                show_labels=False,
            ),
            static=True,
            strict=True,
        )
    groups = (
        ("world/unreachable", list(tl.unreachable), style.UNREACHABLE),
        ("world/past/picked", [d.apple for d in tl.done if d.event == "picked"], style.PAST_PICKED),
        (
            "world/past/missing",
            [d.apple for d in tl.done if d.event == "missing"],
            style.PAST_MISSING,
        ),
    )
    for path, ids, rgba in groups:
        if ids:
            pts = [tl.apples[a].xyz for a in ids]
            radii = [tl.apples[a].radius_m for a in ids]
            rec.log(
                path, rr.Points3D(pts, radii=radii, colors=rgba, labels=ids, show_labels=False),
                static=True, strict=True,
            )  # fmt: skip
    if tl.continuation:
        rec.log(
            "log",
            rr.TextLog(f"continuation plan from {tl.at_s:.0f} s: the past is greyed out"),
            static=True,
            strict=True,
        )


def _apples(rr: Any, rec: Any, tl: PlanTimeline) -> None:
    gone = {d.apple for d in tl.done} | set(tl.unreachable)
    picks: dict[str, list[tuple[float, str]]] = {}
    for r in tl.robots:
        for s in r.steps:
            picks.setdefault(s.zone, []).extend((p.done_s, p.apple) for p in s.picks)
    for z in tl.zones:
        left = [a for a in z.apples if a not in gone]
        left += [a for _, a in picks.get(z.id, []) if a not in left]
        if not left:
            continue
        times, rows = [0.0], [list(left)]
        for t_s, apple in sorted(picks.get(z.id, [])):
            left.remove(apple)
            times.append(t_s)
            rows.append(list(left))
        flat = [a for row in rows for a in row]
        pts = np.array([tl.apples[a].xyz for a in flat]).reshape(-1, 3)
        radii = np.array([tl.apples[a].radius_m for a in flat])
        path = f"world/apples/{z.tree}/{z.id}"
        rec.log(path, rr.Points3D.from_fields(colors=style.APPLE), static=True, strict=True)
        columns = rr.Points3D.columns(positions=pts, radii=radii).partition([len(r) for r in rows])
        rec.send_columns(path, indexes=_times(rr, np.array(times)), columns=columns, strict=True)


def _robot(rr: Any, rec: Any, tl: PlanTimeline, k: int, r: RobotTimeline) -> None:
    root = f"world/robots/{r.id}"
    color = style.robot_color(k)
    if r.steps:
        strip_colors = [
            style.DETOUR if s.status == "detour" else style.DRIVE if s.status == "drive" else color
            for s in r.steps
        ]
        rec.log(
            f"{root}/route",
            rr.LineStrips3D([s.path for s in r.steps], radii=0.01, colors=strip_colors),
            static=True,
            strict=True,
        )
    t = sample_times(r, tl.makespan_s, SAMPLE_S)
    shoulder, base, tip = at(r.shoulder, t), at(r.base, t), at(r.tip, t)
    waiting = np.zeros(len(t), dtype=bool)
    for a, b in r.waits:
        waiting |= (t >= a) & (t < b)
    colors = np.where(waiting[:, None], np.array(style.WAITING), np.array(color)).astype(np.uint8)
    idx = _times(rr, t)
    rec.send_columns(
        f"{root}/shoulder",
        indexes=idx,
        columns=rr.Points3D.columns(
            positions=shoulder, radii=np.full(len(t), r.shoulder_radius_m), colors=colors
        ),
        strict=True,
    )
    half = np.tile(np.array(style.BASE_HALF_SIZE_M), (len(t), 1))
    centers = base + np.array([0.0, 0.0, style.BASE_HALF_SIZE_M[2]])
    rec.log(f"{root}/base", rr.Boxes3D.from_fields(colors=color), static=True, strict=True)
    rec.send_columns(
        f"{root}/base",
        indexes=idx,
        columns=rr.Boxes3D.columns(centers=centers, half_sizes=half),
        strict=True,
    )
    rec.log(f"{root}/arm", rr.LineStrips3D.from_fields(colors=color, radii=0.02), static=True)
    strips = np.stack([shoulder, tip], axis=1)
    rec.send_columns(
        f"{root}/arm", indexes=idx, columns=rr.LineStrips3D.columns(strips=strips), strict=True
    )
    _progress(rr, rec, tl, r)
    _log(rr, rec, r)


def _progress(rr: Any, rec: Any, tl: PlanTimeline, r: RobotTimeline) -> None:
    past = sorted(d.t_s for d in tl.done if d.robot == r.id and d.event == "picked")
    done_s = np.array([0.0, *past, *(p.done_s for p in r.picks)])
    counts = np.arange(len(done_s), dtype=np.float64)
    rec.send_columns(
        f"progress/{r.id}",
        indexes=_times(rr, done_s),
        columns=rr.Scalars.columns(scalars=counts),
        strict=True,
    )


def _log(rr: Any, rec: Any, r: RobotTimeline) -> None:
    times, lines, levels = [], [], []
    for a, b in r.waits:
        times.append(a)
        lines.append(f"{r.id} waits {b - a:.0f} s for another robot")
        levels.append("WARN")
    for s in r.steps:
        times.append(s.start_s)
        lines.append(f"{r.id} step {s.index}: {s.status} to {s.zone}, {len(s.picks)} picks")
        levels.append("INFO")
    times.append(r.finish_s)
    lines.append(f"{r.id} done")
    levels.append("INFO")
    order = np.argsort(np.asarray(times), kind="stable")
    rec.send_columns(
        "log",
        indexes=_times(rr, np.asarray(times)[order]),
        columns=rr.TextLog.columns(
            text=[lines[i] for i in order], level=[levels[i] for i in order]
        ),
        strict=True,
    )


def blueprint(rr: Any) -> Any:
    rrb = rr.blueprint
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="orchard"),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="progress", name="apples picked"),
                rrb.TextLogView(origin="log", name="events"),
            ),
            column_shares=[3, 1],
        ),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline=TIMELINE, playback_speed=PLAYBACK_SPEED, play_state="playing"),
    )


def record(tl: PlanTimeline, wood: DisplayMesh, rec: Any) -> None:
    """Log the whole plan into the recording stream ``rec``."""
    rr = _rr()
    _static(rr, rec, tl, wood)
    _apples(rr, rec, tl)
    for k, r in enumerate(tl.robots):
        _robot(rr, rec, tl, k, r)
    rec.flush()


def recording_id(tl: PlanTimeline) -> str:
    """``orchard-<world>-<first 12 hex digits of plan.json's sha256>``: the same plan, the
    same recording (a viewer merges recordings of one id); another plan, another one."""
    digest = hashlib.sha256((tl.folder / PLAN_FILE).read_bytes()).hexdigest()[:12]
    return f"orchard-{tl.name}-{digest}"


def _stream(rr: Any, tl: PlanTimeline) -> Any:
    return rr.RecordingStream(APPLICATION_ID, recording_id=recording_id(tl), send_properties=False)


def is_orchard_recording(path: Path) -> bool:
    """True when ``path`` is a Rerun file orchard wrote (application id ``orchard``)."""
    chunk = require("rerun.chunk", "view")
    try:
        entries = chunk.RrdReader(path).recordings()
    except Exception:  # anything unreadable is not ours
        return False
    return bool(entries) and all(e.application_id == APPLICATION_ID for e in entries)


def save_recording(tl: PlanTimeline, wood: DisplayMesh, out: Path) -> None:
    rr = _rr()
    rec = _stream(rr, tl)
    rec.save(out, default_blueprint=blueprint(rr))
    record(tl, wood, rec)
    rec.disconnect()


def export_rerun(plan_dir: str | Path, rrd: str | Path) -> Path:
    """Write the plan folder's recording to ``rrd`` (``.rrd``), atomically."""
    _rr()
    out = check_target(rrd, "--save", ".rrd", is_orchard_recording)
    tl = read_timeline(plan_dir)
    wood = read_display_mesh(plan_dir, MAX_WOOD_FACES)
    return write_file(out, lambda tmp: save_recording(tl, wood, tmp))


def view(plan_dir: str | Path) -> None:
    """Open the plan in a Rerun viewer (spawned as its own process)."""
    rr = _rr()
    tl = read_timeline(plan_dir)
    wood = read_display_mesh(plan_dir, MAX_WOOD_FACES)
    rec = _stream(rr, tl)
    rec.spawn(default_blueprint=blueprint(rr))
    record(tl, wood, rec)
    rec.disconnect()
