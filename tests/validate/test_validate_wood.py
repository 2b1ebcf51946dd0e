"""The findings do not depend on how the wood is read or where the questions run.

A plan with planted faults (a move through a branch, an arm through a trunk, an apple
out of reach, a step too short, robots too close, a missing pick) is checked serially
and on engines (a local pool, a Dask cluster), against the obstacle file's per-tree
pieces, against the whole file, and against the mesh in memory: the same findings, one
for one and in the same order, and the same arm summary.
"""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh
from mutate import move_apple, set_path
from validate_world import GoodPlan

import orchard.validate.crossings as crossings
import orchard.validate.queries as queries
from orchard.engine import DaskEngine, LocalEngine
from orchard.engine.local import serial_map
from orchard.obstacle_file import read_layout
from orchard.plan.planfile import dumps_plan
from orchard.validate import Report, check_plan, check_plan_folder
from orchard.validate.queries import QueryBook, make_tasks
from orchard.validate.wood import WoodQueries, survey_file
from orchard.world import write_obstacles
from orchard.world.export import wood_arrays

Plan = dict[str, Any]
PLANTED = {"collision", "arm", "reach", "timing", "safety", "robot", "coverage"}


def _trunk_behind(plan: Plan) -> tuple[str, np.ndarray]:
    """A picked apple and a place just behind the trunk as seen from its zone's centre."""
    bases = {t["id"]: np.asarray(t["base"]) for t in plan["world"]["tree_list"]}
    zones = {z["id"]: z for z in plan["zones"]}
    for robot in plan["robots"]:
        for step in robot["route"]:
            zone = zones[step["zone"]]
            centre = np.asarray(zone["center"])
            axis = bases[zone["tree"]] + [0.0, 0.0, centre[2]]
            gap = float(np.linalg.norm(axis - centre))
            if step["picks"] and 0.2 < gap < 0.6 and 0.3 < centre[2] < 2.5:
                return step["picks"][0], axis + (axis - centre) / gap * 0.12
    raise AssertionError("no zone centre near a trunk in the good plan")


def faulty_plan(good: GoodPlan) -> Plan:
    plan = copy.deepcopy(good.data)
    step = plan["robots"][0]["route"][1]  # a move through a side branch
    tree = good.world.tree(step["zone"].split("-")[0])
    branch = (tree.branch_p0[1] + tree.branch_p1[1]) / 2.0
    path = step["move"]["path"]
    set_path(plan, 0, 1, [path[0], branch.tolist(), *path[1:]], drive=False)
    apple, behind = _trunk_behind(plan)  # an arm through a trunk
    move_apple(plan, apple, behind)
    far = plan["robots"][1]["route"][-1]["picks"][0]  # an apple out of reach
    move_apple(plan, far, np.asarray(plan["zones"][0]["center"]) + [0.0, 0.0, 1.5])
    plan["robots"][1]["route"][2]["end_s"] -= 1.0  # a step too short
    plan["robots"][0]["safety_distance_m"] = 50.0  # robots too close (and a robot figure)
    plan["robots"][1]["route"][3]["picks"].pop()  # a missing apple
    return plan


@pytest.fixture(scope="module")
def folders(good: GoodPlan, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Plan]:
    """The faulty plan beside the obstacle file with pieces, and beside the same
    triangles in a PLY without pieces (written by trimesh, as older plan folders are)."""
    plan = faulty_plan(good)
    root = tmp_path_factory.mktemp("wood")
    pieces, whole = root / "pieces", root / "whole"
    for folder in (pieces, whole):
        folder.mkdir()
        (folder / "plan.json").write_text(dumps_plan(plan), encoding="utf-8")
    shutil.copy(good.folder / "obstacles.ply", pieces / "obstacles.ply")
    mesh = trimesh.load(pieces / "obstacles.ply", process=False)
    (whole / "obstacles.ply").write_bytes(mesh.export(file_type="ply", encoding="binary"))
    with_pieces = read_layout(pieces / "obstacles.ply")
    without = read_layout(whole / "obstacles.ply")
    assert with_pieces is not None and with_pieces.n_pieces == len(good.world.trees)
    assert without is not None and not without.has_pieces and without.n_pieces == 1
    return pieces, whole, plan


def _same(reports: dict[str, Report]) -> None:
    first = next(iter(reports.values()))
    assert {f.kind for f in first.findings} >= PLANTED, first.findings
    for name, report in reports.items():
        assert report.findings == first.findings, name
        assert report.arm == first.arm, name


def test_findings_are_the_same_serially_in_parallel_whole_and_in_pieces(
    good: GoodPlan, folders: tuple[Path, Path, Plan], monkeypatch: pytest.MonkeyPatch
) -> None:
    pieces, whole, plan = folders
    monkeypatch.setattr(queries, "TASK_QUERIES", 16)  # several tasks for the pool
    wood = survey_file(pieces / "obstacles.ply")
    assert wood is not None
    book = QueryBook()
    report = check_plan_folder(pieces)
    assert len(make_tasks(_questions(plan, book), wood, split=True)) > 4
    pool = LocalEngine(2)
    _same(
        {
            "pieces, serial": report,
            "pieces, local pool": check_plan_folder(pieces, engine=pool),
            "pieces read whole": check_plan_folder(pieces, pieces=False),
            "whole file, serial": check_plan_folder(whole),
            "whole file, local pool": check_plan_folder(whole, engine=pool),
            "mesh in memory": check_plan(plan, good.mesh),
        }
    )


def test_findings_are_the_same_on_a_dask_cluster(
    folders: tuple[Path, Path, Plan], monkeypatch: pytest.MonkeyPatch
) -> None:
    pieces, _, _ = folders
    monkeypatch.setattr(queries, "TASK_QUERIES", 16)
    _same(
        {
            "serial": check_plan_folder(pieces),
            "dask": check_plan_folder(pieces, engine=DaskEngine(workers=2)),
        }
    )


def _questions(plan: Plan, book: QueryBook) -> queries.Queries:
    from orchard.validate.arm import check_arm
    from orchard.validate.moves import check_moves

    check_moves(plan, book)
    check_arm(plan, book)
    return book.queries()


def test_every_answer_is_the_whole_meshs(good: GoodPlan, monkeypatch: pytest.MonkeyPatch) -> None:
    """Random sweeps, segments and points around the block, answered from the pieces and
    from the whole file: equal, to the last bit (the whole file's ray crossings found
    through an xy grid, each piece's by a scan)."""
    per_tree = max(len(wood_arrays(t)[1]) for t in good.world.trees)
    monkeypatch.setattr(crossings, "GRID_FACES", 2 * per_tree)
    assert len(good.mesh.faces) > crossings.GRID_FACES  # the whole file: a grid
    path = good.folder / "obstacles.ply"
    by_piece, by_whole = survey_file(path), survey_file(path, pieces=False)
    assert by_piece is not None and by_whole is not None
    assert by_piece.n_pieces == len(good.world.trees) and by_whole.n_pieces == 1
    assert by_piece.closed and by_whole.closed
    rng = np.random.default_rng(3)
    lo, hi = good.mesh.bounds
    a = rng.uniform(lo - 0.3, hi + 0.3, size=(300, 3))
    b = a + rng.normal(scale=0.6, size=(300, 3))
    on_axes = np.vstack(
        [(t.branch_p0 + t.branch_p1) / 2.0 for t in good.world.trees]
    )  # inside the wood
    points = np.vstack([a, on_axes])
    answers = []
    for wood in (by_piece, by_whole):
        with WoodQueries(wood) as q:
            answers.append(
                (
                    [q.hits(x, y, 0.05) for x, y in zip(a, b, strict=True)],
                    [q.distance(x, y) for x, y in zip(a, b, strict=True)],
                    [q.inside(p) for p in points],
                )
            )
    (hits, dists, inside), whole = answers
    assert (hits, dists, inside) == whole
    for wood in (by_piece, by_whole):  # all at once, piece by piece: the same answers
        with WoodQueries(wood) as q:
            many = q.sweeps(a, b, np.full(len(a), 0.05), a, b)
        assert many[0].tolist() == hits and many[1].tolist() == dists
        for cap in (0.02, 0.07, 0.2):  # capped: the distances below the cap, inf beyond
            with WoodQueries(wood, grow_m=max(cap, 0.05)) as q:
                hits_c, dists_c = q.sweeps(a, b, np.full(len(a), 0.05), a, b, dist_cap_m=cap)
            assert hits_c.tolist() == hits
            assert dists_c.tolist() == [d if d < cap else np.inf for d in dists]
            assert 0 < np.isfinite(dists_c).sum() < len(a)
        with WoodQueries(wood, grow_m=0.05) as q, pytest.raises(ValueError, match="distance cap"):
            q.sweeps(a, b, np.full(len(a), 0.05), a, b, dist_cap_m=0.1)  # beyond its grids
    assert 0 < sum(hits) < len(hits)
    assert any(d == 0.0 for d in dists) and any(0.0 < d < np.inf for d in dists)
    assert all(inside[len(a) :]) and not all(inside)


def test_an_obstacle_file_of_another_kind_is_read_whole(
    good: GoodPlan, folders: tuple[Path, Path, Plan], tmp_path: Path
) -> None:
    pieces, _, plan = folders
    glb = dict(plan, obstacles="obstacles.glb")
    (tmp_path / "plan.json").write_text(dumps_plan(glb), encoding="utf-8")
    write_obstacles(good.world, tmp_path / "obstacles.glb")
    assert survey_file(tmp_path / "obstacles.glb") is None  # not orchard's PLY: no pieces
    _same({"pieces": check_plan_folder(pieces), "glb": check_plan_folder(tmp_path)})


class _RecordingEngine(LocalEngine):
    """Two workers on paper; records ``prepare`` and answers in this process."""

    def __init__(self) -> None:
        super().__init__(2)
        self.prepared: list[str] = []

    def prepare(self, fn: Any) -> None:
        self.prepared.append(fn.__module__)

    def __call__(self, fn: Any, tasks: Any) -> Any:
        return serial_map(fn, tasks)


def test_the_pool_is_prepared_for_a_sound_plan_only(good: GoodPlan, tmp_path: Path) -> None:
    """The validator starts its workers' fork server once the plan is read and sound
    (its import then overlaps the wood's reading), and not for a plan it refuses."""
    engine = _RecordingEngine()
    assert check_plan_folder(good.folder, engine=engine).findings == []
    assert engine.prepared == ["orchard.validate.queries"]
    broken = tmp_path / "broken"
    shutil.copytree(good.folder, broken)
    data = json.loads((broken / "plan.json").read_text(encoding="utf-8"))
    del data["robots"]
    (broken / "plan.json").write_text(json.dumps(data), encoding="utf-8")
    refused = _RecordingEngine()
    assert check_plan_folder(broken, engine=refused).findings
    assert refused.prepared == []


class _Answers:
    """An engine's results read in this process, noting when the first is read."""

    def __init__(self, results: Any, events: list[str], handed_out: bool) -> None:
        self._results, self._events = iter(results), events
        if handed_out:
            self.handed_out = True

    def __iter__(self) -> _Answers:
        return self

    def __next__(self) -> Any:
        self._events.append("answer read")
        return next(self._results)


@pytest.mark.parametrize("handed_out", [True, False])
def test_the_rules_without_wood_run_before_the_first_answer_when_tasks_are_out(
    good: GoodPlan, handed_out: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An engine that has handed every task out on the call (the local pool) lets the
    rules without wood run at once; a lazy one (Dask) once the first answer is back.
    The findings are the same either way."""
    import orchard.validate.checker as checker

    events: list[str] = []
    rows = checker.check_rows

    def noted_rows(plan: Any) -> Any:
        events.append("rules")
        return rows(plan)

    monkeypatch.setattr(checker, "check_rows", noted_rows)
    monkeypatch.setattr(queries, "TASK_QUERIES", 40)  # several tasks, so the engine is asked

    class Engine(LocalEngine):
        def __init__(self) -> None:
            super().__init__(2)

        def prepare(self, fn: Any) -> None:
            pass

        def __call__(self, fn: Any, tasks: Any) -> Any:
            return _Answers(serial_map(fn, tasks), events, handed_out)

    assert check_plan_folder(good.folder, engine=Engine()).findings == []
    first = events.index("answer read")
    assert ("rules" in events[:first]) is handed_out
    assert "rules" in events
