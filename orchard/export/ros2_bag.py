"""A plan as a ROS 2 bag (MCAP, ``ros2`` profile, CDR), standard message types only.

Every message is stamped (header and log time) with plan time: nanoseconds since the
plan's start. Frame ``map``, metres, z up. Topics (``docs/export.md``):

=============================  ================================  =================================
topic                          type                              when
=============================  ================================  =================================
``/orchard/wood``              visualization_msgs/msg/MarkerArray  t = 0 (one TRIANGLE_LIST)
``/orchard/zones``             visualization_msgs/msg/MarkerArray  t = 0 (centres, ids)
``/orchard/apples``            visualization_msgs/msg/MarkerArray  t = 0, then at every pick
``/orchard/<robot>/path``      nav_msgs/msg/Path                   t = 0 (shoulder route)
``/orchard/<robot>/shoulder``  geometry_msgs/msg/PoseStamped       along the route
``/orchard/<robot>/base``      geometry_msgs/msg/PoseStamped       along the route
``/orchard/<robot>/picks``     visualization_msgs/msg/MarkerArray  at every step's start
=============================  ================================  =================================

The bag needs ``mcap`` and ``mcap-ros2-support`` (``pip install 'orchard[ros]'``),
imported only here.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from orchard.export import style
from orchard.export.display_mesh import DisplayMesh
from orchard.export.extras import require
from orchard.export.ros2_msgdefs import msgdef
from orchard.export.target import write_file
from orchard.export.timeline import PlanTimeline, RobotTimeline, at, sample_times

FRAME = "map"
SAMPLE_S = 1.0  # poses at least every second while a robot moves or works
MAX_WOOD_FACES = 200_000
TAG = "orchard-export/1"  # metadata record "orchard" of every bag orchard writes
PATH_T = "nav_msgs/msg/Path"
POSE_T = "geometry_msgs/msg/PoseStamped"
MARKERS_T = "visualization_msgs/msg/MarkerArray"
SPHERE, LINE_STRIP, SPHERE_LIST, TEXT, TRIANGLE_LIST = 2, 4, 7, 9, 11
ADD, DELETE = 0, 2
APPLE_M = 0.08  # drawn apple diameter


def _ns(t_s: float) -> int:
    return round(t_s * 1e9)


def _stamp(t_s: float) -> dict[str, int]:
    ns = _ns(t_s)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _header(t_s: float) -> dict[str, Any]:
    return {"stamp": _stamp(t_s), "frame_id": FRAME}


def _point(p: Any) -> dict[str, float]:
    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}


def _pose(t_s: float, p: Any) -> dict[str, Any]:
    orientation = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    return {"header": _header(t_s), "pose": {"position": _point(p), "orientation": orientation}}


def _color(rgba: tuple[int, ...]) -> dict[str, float]:
    r, g, b, a = style.unit(rgba)
    return {"r": r, "g": g, "b": b, "a": a}


def _marker(
    t_s: float,
    ns: str,
    marker_id: int,
    kind: int,
    points: Iterable[Any] = (),
    *,
    scale: float = 1.0,
    color: tuple[int, ...] = style.ZONE,
    text: str = "",
    at_xyz: Any = (0.0, 0.0, 0.0),
    action: int = ADD,
) -> dict[str, Any]:
    pose = _pose(t_s, at_xyz)["pose"]
    return {
        "header": _header(t_s),
        "ns": ns,
        "id": marker_id,
        "type": kind,
        "action": action,
        "pose": pose,
        "scale": {"x": scale, "y": scale, "z": scale},
        "color": _color(color),
        "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": False,
        "points": [_point(p) for p in points],
        "colors": [],
        "text": text,
    }


Message = tuple[int, int, str, str, dict[str, Any]]  # (log ns, order, topic, type, message)


def _static(tl: PlanTimeline, wood: DisplayMesh) -> list[Message]:
    out: list[Message] = []
    tri = wood.vertices[wood.faces.reshape(-1)]
    out.append(
        (
            0,
            0,
            "/orchard/wood",
            MARKERS_T,
            {"markers": [_marker(0, "wood", 0, TRIANGLE_LIST, tri, color=style.WOOD)]},
        )
    )
    centers = [z.center for z in tl.zones]
    markers = [_marker(0, "zone_centers", 0, SPHERE_LIST, centers, scale=0.06)]
    markers += [
        _marker(
            0,
            "zone_ids",
            k,
            TEXT,
            text=z.id,
            scale=0.12,
            at_xyz=z.center + np.array([0.0, 0.0, 0.1]),
        )
        for k, z in enumerate(tl.zones)
    ]
    out.append((0, 1, "/orchard/zones", MARKERS_T, {"markers": markers}))
    return out


def _apples(tl: PlanTimeline) -> Iterator[Message]:
    """The apples still on the trees, one SPHERE_LIST per zone, re-sent after every pick."""
    done = {d.apple for d in tl.done}
    gone = done | set(tl.unreachable)
    zone_index = {z.id: k for k, z in enumerate(tl.zones)}
    left: dict[str, list[str]] = {z.id: [a for a in z.apples if a not in gone] for z in tl.zones}
    events = []
    for r in tl.robots:
        for s in r.steps:
            for p in s.picks:
                if p.apple not in left[s.zone]:
                    left[s.zone].append(p.apple)
                events.append((p.done_s, s.zone, p.apple))
    events.sort()

    def zone_marker(t_s: float, zone: str) -> dict[str, Any]:
        pts = [tl.apples[a].xyz for a in left[zone]]
        if not pts:
            return _marker(t_s, "apples", zone_index[zone], SPHERE_LIST, action=DELETE)
        return _marker(
            t_s, "apples", zone_index[zone], SPHERE_LIST, pts, scale=APPLE_M, color=style.APPLE
        )

    first = [zone_marker(0, z.id) for z in tl.zones if left[z.id]]
    unreachable = [tl.apples[a].xyz for a in tl.unreachable]
    if unreachable:
        first.append(
            _marker(
                0,
                "unreachable",
                0,
                SPHERE_LIST,
                unreachable,
                scale=APPLE_M,
                color=style.UNREACHABLE,
            )
        )
    for event, rgba in (("picked", style.PAST_PICKED), ("missing", style.PAST_MISSING)):
        past = [tl.apples[d.apple].xyz for d in tl.done if d.event == event]
        if past:
            first.append(
                _marker(0, f"done_{event}", 0, SPHERE_LIST, past, scale=APPLE_M, color=rgba)
            )
    yield (0, 2, "/orchard/apples", MARKERS_T, {"markers": first})
    for t_s, zone, apple in events:
        left[zone].remove(apple)
        yield (_ns(t_s), 2, "/orchard/apples", MARKERS_T, {"markers": [zone_marker(t_s, zone)]})


def _path(k: int, r: RobotTimeline) -> Iterator[Message]:
    route_t = np.concatenate([[0.0], *(s.vertex_s for s in r.steps)])
    route_p = np.vstack([r.depot[None, :], *(s.path for s in r.steps)])
    poses = [_pose(t, p) for t, p in zip(route_t, route_p, strict=True)]
    yield (0, 10 + 4 * k, f"/orchard/{r.id}/path", PATH_T, {"header": _header(0), "poses": poses})


def _poses(tl: PlanTimeline, k: int, r: RobotTimeline, name: str) -> Iterator[Message]:
    """Shoulder or base poses: at every knot, and every ``SAMPLE_S`` while the robot moves
    (both stand still while the arm works)."""
    knots, order = (r.shoulder, 11) if name == "shoulder" else (r.base, 12)
    times = sample_times(r, tl.makespan_s, SAMPLE_S, while_working=False)
    for t, p in zip(times, at(knots, times), strict=True):
        yield (_ns(t), order + 4 * k, f"/orchard/{r.id}/{name}", POSE_T, _pose(t, p))


def _pick_sequences(k: int, r: RobotTimeline) -> Iterator[Message]:
    color = style.robot_color(k)
    for s in r.steps:
        seq = [s.center, *(p.xyz for p in s.picks), s.center]
        ids = " ".join(p.apple for p in s.picks)
        m = _marker(
            s.start_s, "pick_sequence", s.index, LINE_STRIP, seq, scale=0.01, color=color, text=ids
        )
        yield (_ns(s.start_s), 13 + 4 * k, f"/orchard/{r.id}/picks", MARKERS_T, {"markers": [m]})


def bag_messages(tl: PlanTimeline, wood: DisplayMesh) -> Iterator[Message]:
    """Every message of the bag, made as they are written, in log-time order (ties in a
    fixed topic order)."""
    streams: list[Iterable[Message]] = [_static(tl, wood), _apples(tl)]
    for k, r in enumerate(tl.robots):
        streams += [_path(k, r), _poses(tl, k, r, "shoulder"), _poses(tl, k, r, "base")]
        streams.append(_pick_sequences(k, r))
    return heapq.merge(*streams, key=lambda m: (m[0], m[1]))


def is_orchard_bag(path: Path) -> bool:
    """True when ``path`` is an MCAP file orchard wrote (its ``orchard`` metadata record)."""
    reader_mod = require("mcap.reader", "ros")
    try:
        with path.open("rb") as f:
            reader = reader_mod.make_reader(f)
            return any(
                m.name == "orchard" and m.metadata.get("format") == TAG
                for m in reader.iter_metadata()
            )
    except Exception:  # anything unreadable is not ours
        return False


def write_bag(tl: PlanTimeline, wood: DisplayMesh, out: Path) -> None:
    writer_mod = require("mcap_ros2.writer", "ros")
    msgs = bag_messages(tl, wood)
    with out.open("wb") as f:
        writer = writer_mod.Writer(f)
        schemas = {t: writer.register_msgdef(t, msgdef(t)) for t in (PATH_T, POSE_T, MARKERS_T)}
        for log_ns, _, topic, kind, message in msgs:
            writer.write_message(
                topic, schemas[kind], message, log_time=log_ns, publish_time=log_ns
            )
        writer.add_metadata(
            "orchard",
            {"format": TAG, "world": tl.name, "frame": FRAME, "makespan_s": f"{tl.makespan_s:.9f}"},
        )
        writer.finish()


def require_ros() -> None:
    """:class:`~orchard.export.extras.MissingExtraError` unless the bag's libraries are there."""
    require("mcap.reader", "ros")
    require("mcap_ros2.writer", "ros")


def write_bag_file(tl: PlanTimeline, wood: DisplayMesh, out: Path) -> Path:
    """The bag written to ``out`` (checked by :func:`~orchard.export.target.check_target`)
    through a temporary file."""
    return write_file(out, lambda tmp: write_bag(tl, wood, tmp))
