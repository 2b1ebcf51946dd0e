"""Exports of a written plan folder: a Rerun recording, a ROS 2 bag (MCAP), per-robot CSVs.

Every exporter reads only the plan folder (``plan.json`` and the obstacle mesh it
names) through :mod:`orchard.plan_reader`, like the validator, never planner
internals. The shared part is :mod:`orchard.export.timeline`: where every robot's
shoulder, base and arm tip are at any plan second, and when each apple is picked.
The Rerun and ROS 2 exporters import their optional libraries lazily
(``orchard[view]``, ``orchard[ros]``); :mod:`orchard.export.extras` turns a missing
one into a one-line error naming the pip command. See ``docs/export.md``.
"""

from __future__ import annotations

from pathlib import Path

from orchard.errors import InputError


def export_plan(
    plan_dir: str | Path, *, ros2: str | Path | None = None, tasks: str | Path | None = None
) -> list[Path]:
    """Write the requested exports of a plan folder (a bag, a task folder); every target
    and the plan are checked before anything is written. The files written, in order."""
    from orchard.export import ros2_bag, tasks_csv
    from orchard.export.display_mesh import read_display_mesh
    from orchard.export.target import check_target
    from orchard.export.timeline import read_timeline

    if ros2 is None and tasks is None:
        raise InputError("nothing to export: give --ros2 FILE.mcap and/or --tasks DIR")
    bag = None
    if ros2 is not None:
        ros2_bag.require_ros()
        bag = check_target(ros2, "--ros2", ".mcap", ros2_bag.is_orchard_bag)
    if tasks is not None:
        tasks_csv.check_tasks_dir(plan_dir, tasks)
    timeline = read_timeline(plan_dir)
    written = []
    if bag is not None:
        wood = read_display_mesh(plan_dir, ros2_bag.MAX_WOOD_FACES)
        written.append(ros2_bag.write_bag_file(timeline, wood, bag))
    if tasks is not None:
        written.append(tasks_csv.write_tasks(timeline, tasks))
    return written
