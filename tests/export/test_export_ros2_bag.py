"""The ROS 2 bag, read back with mcap-ros2-support's own reader and checked against the plan."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from conftest import picks_of
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from orchard.errors import InputError
from orchard.export import export_plan

SPHERE_LIST, LINE_STRIP, DELETE = 7, 4, 2


@dataclass(frozen=True)
class Msg:
    log_time_ns: int
    ros_msg: Any


def _read(bag: Path) -> dict[str, list[Msg]]:
    """Every message by topic, in log-time order, decoded by mcap-ros2-support's decoder."""
    topics: dict[str, list[Msg]] = defaultdict(list)
    with bag.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            topics[channel.topic].append(Msg(message.log_time, decoded))
    return topics


def _types(bag: Path) -> dict[str, str]:
    with bag.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}


@pytest.fixture(scope="module")
def block_bag(block_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return export_plan(block_dir, ros2=tmp_path_factory.mktemp("bag") / "block.mcap")[0]


def test_topics_and_types(block_bag: Path, block: dict[str, Any]) -> None:
    types = _types(block_bag)
    want = {
        "/orchard/wood": "visualization_msgs/msg/MarkerArray",
        "/orchard/zones": "visualization_msgs/msg/MarkerArray",
        "/orchard/apples": "visualization_msgs/msg/MarkerArray",
    }
    for r in block["robots"]:
        want[f"/orchard/{r['id']}/path"] = "nav_msgs/msg/Path"
        want[f"/orchard/{r['id']}/shoulder"] = "geometry_msgs/msg/PoseStamped"
        want[f"/orchard/{r['id']}/base"] = "geometry_msgs/msg/PoseStamped"
        want[f"/orchard/{r['id']}/picks"] = "visualization_msgs/msg/MarkerArray"
    assert types == want


def test_bag_matches_plan(block_bag: Path, block: dict[str, Any]) -> None:
    topics = _read(block_bag)
    makespan_ns = round(block["metrics"]["makespan_s"] * 1e9)
    times = [m.log_time_ns for ms in topics.values() for m in ms]
    assert min(times) == 0 and max(times) == makespan_ns
    for m in (m for ms in topics.values() for m in ms):
        stamp = m.ros_msg.header.stamp if hasattr(m.ros_msg, "header") else None
        if stamp is not None:
            assert stamp.sec * 10**9 + stamp.nanosec == m.log_time_ns
    plan_picks = picks_of(block)
    seen: list[str] = []
    for r in block["robots"]:
        (path,) = topics[f"/orchard/{r['id']}/path"]
        assert path.ros_msg.header.frame_id == "map"
        assert len(path.ros_msg.poses) == 1 + sum(len(s["move"]["path"]) for s in r["route"])
        last = path.ros_msg.poses[-1].pose.position
        assert [last.x, last.y, last.z] == pytest.approx(r["route"][-1]["move"]["path"][-1])
        picks = topics[f"/orchard/{r['id']}/picks"]
        assert len(picks) == len(r["route"])  # one pick sequence per route step
        ids = [a for m in picks for a in m.ros_msg.markers[0].text.split()]
        assert ids == plan_picks[r["id"]]
        seen += ids
        for m, step in zip(picks, r["route"], strict=True):
            (marker,) = m.ros_msg.markers
            assert marker.type == LINE_STRIP and len(marker.points) == len(step["picks"]) + 2
            assert m.log_time_ns == round(step["start_s"] * 1e9)
        for name in ("shoulder", "base"):
            poses = topics[f"/orchard/{r['id']}/{name}"]
            assert poses[0].log_time_ns == 0 and poses[-1].log_time_ns == makespan_ns
        final = topics[f"/orchard/{r['id']}/shoulder"][-1].ros_msg.pose.position
        assert [final.x, final.y, final.z] == pytest.approx(r["route"][-1]["move"]["path"][-1])
    assert len(seen) == len(set(seen))  # every picked apple once
    # apples: all on the trees at 0, one update per pick, none left at the end
    apples = topics["/orchard/apples"]
    assert len(apples) == 1 + len(seen)
    on_tree: dict[tuple[str, int], int] = {}
    for m in apples:
        for marker in m.ros_msg.markers:
            on_tree[(marker.ns, marker.id)] = 0 if marker.action == DELETE else len(marker.points)
        if m is apples[0]:
            assert sum(n for (ns, _), n in on_tree.items() if ns == "apples") == len(seen)
    assert sum(n for (ns, _), n in on_tree.items() if ns == "apples") == 0
    (wood,) = topics["/orchard/wood"]
    assert len(wood.ros_msg.markers[0].points) % 3 == 0 and wood.ros_msg.markers[0].points
    (zones,) = topics["/orchard/zones"]
    assert len(zones.ros_msg.markers[0].points) == len(block["zones"])


def test_same_plan_same_bytes(block_dir: Path, block_bag: Path, tmp_path: Path) -> None:
    again = export_plan(block_dir, ros2=tmp_path / "again.mcap")[0]
    assert again.read_bytes() == block_bag.read_bytes()
    assert export_plan(block_dir, ros2=again) == [again]  # orchard's own bag: replaced


def test_continuation_past_is_marked(continuation_dir: Path, tmp_path: Path) -> None:
    import json

    plan = json.loads((continuation_dir / "plan.json").read_text(encoding="utf-8"))
    bag = export_plan(continuation_dir, ros2=tmp_path / "c.mcap")[0]
    first = _read(bag)["/orchard/apples"][0].ros_msg.markers
    by_ns = {m.ns: m for m in first}
    picked = [d for d in plan["done"] if d["event"] == "picked"]
    assert len(by_ns["done_picked"].points) == len(picked)
    assert len(by_ns["done_missing"].points) == len(plan["done"]) - len(picked)
    grey = by_ns["done_picked"].color
    assert grey.r == grey.g == grey.b  # greyed out
    on_tree = sum(len(m.points) for m in first if m.ns == "apples")
    assert on_tree == sum(len(p) for p in picks_of(plan).values())


def test_refuses_a_file_it_did_not_write(hand_dir: Path, tmp_path: Path) -> None:
    theirs = tmp_path / "theirs.mcap"
    theirs.write_bytes(b"not a bag")
    with pytest.raises(InputError, match="orchard did not write it"):
        export_plan(hand_dir, ros2=theirs)
    assert theirs.read_bytes() == b"not a bag"
    with pytest.raises(InputError, match="must end in .mcap"):
        export_plan(hand_dir, ros2=tmp_path / "x.bag")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["theirs.mcap"]
