"""The tree store: fresh trees are reused, stale or broken ones are planned again."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

from engine_reference import Reference

from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import plan_json
from orchard.plan.store import TreeStore, decode_tree, encode_tree, fingerprint
from orchard.plan.tasks import tree_tasks


def test_store_holds_every_tree_and_reloads_it(reference: Reference) -> None:
    tasks = tree_tasks(reference.world, reference.robot, reference.params)
    store = TreeStore(reference.store_dir)
    assert store.stored_ids() == sorted(t.tree.id for t in tasks)
    assert all(store.load(t) is not None for t in tasks)
    assert store.loaded == len(tasks)


def test_changed_seed_or_robot_makes_every_tree_stale(reference: Reference) -> None:
    store = TreeStore(reference.store_dir)
    for params, robot in (
        (replace(reference.params, seed=reference.params.seed + 1), reference.robot),
        (reference.params, replace(reference.robot, pick_s=reference.robot.pick_s + 1.0)),
    ):
        tasks = tree_tasks(reference.world, robot, params)
        assert all(store.load(t) is None for t in tasks)
    assert store.loaded == 0


def test_fingerprint_sees_every_tree_field(reference: Reference) -> None:
    task = tree_tasks(reference.world, reference.robot, reference.params)[0]
    moved = replace(task, tree=replace(task.tree, row=task.tree.row + 1))
    assert fingerprint(task) == fingerprint(replace(task))
    assert fingerprint(moved) != fingerprint(task)


def test_stale_and_broken_trees_are_recomputed(reference: Reference, tmp_path: Path) -> None:
    folder = tmp_path / ".trees"
    shutil.copytree(reference.store_dir, folder)
    ref = reference
    tasks = tree_tasks(ref.world, ref.robot, ref.params)
    stale_task, broken_task = tasks[0], tasks[1]
    # tree 0: a plan stored under another seed's fingerprint
    other = tree_tasks(ref.world, ref.robot, replace(ref.params, seed=ref.params.seed + 1))[0]
    path = folder / f"{stale_task.tree.id}.json"
    stored_plan = decode_tree(path.read_bytes(), fingerprint(stale_task))
    assert stored_plan is not None
    path.write_bytes(encode_tree(stored_plan, fingerprint(other)))
    # tree 1: a truncated file
    broken = folder / f"{broken_task.tree.id}.json"
    broken.write_bytes(broken.read_bytes()[:100])
    store = TreeStore(folder)
    plan = plan_world(ref.world, ref.robot, ref.params, store=store)
    assert (store.loaded, store.saved) == (len(tasks) - 2, 2)
    assert plan_json(plan) == ref.text
    assert TreeStore(folder).load(stale_task) is not None  # rewritten with the right fingerprint
