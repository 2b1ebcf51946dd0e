"""The geometry questions of a plan, asked all at once: serially or on an engine.

The rules that need the wood (shoulder moves, arm approaches, waypoints) first write
their questions into a :class:`QueryBook` and leave a :class:`Later` in their list of
findings for each; :func:`answer` answers every question, and :func:`resolve` turns
the list into findings, in the order the rules wrote them. Each answer depends only on
its question and the wood (:mod:`orchard.validate.wood`), so it is the same however
the questions are grouped and wherever they run. Serially they are one task in this
process. With an engine (``orchard.engine``: a local pool or Dask) they are sorted by
place (the piece of wood nearest their middle) and cut into tasks of
``TASK_QUERIES``; each task reads the pieces it needs from the obstacle file itself,
so the file must be at the same path for the workers (as it is on one machine). A
mesh held in memory, or an obstacle file without pieces, is always one task in this
process.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from orchard.engine import Engine
from orchard.validate.findings import Finding
from orchard.validate.sweep import DISTANCE_CAP_M
from orchard.validate.wood import WoodIndex, WoodQueries

TASK_QUERIES = 5000  # questions per engine task


@dataclass(frozen=True)
class Later:
    """A finding that waits for the answer to question ``index`` of kind ``kind``:
    ``make(answer)`` is the finding, or None when the answer shows no problem."""

    kind: str
    index: int
    make: Callable[[Any], Finding | None]


@dataclass(frozen=True)
class LaterAll:
    """Findings that wait for the answers to questions ``indices`` of kind ``kind``:
    ``make(answers)`` (an array, one per index) is the list of findings, in order."""

    kind: str
    indices: np.ndarray
    make: Callable[[np.ndarray], list[Finding]]


Pending = Finding | Later | LaterAll


@dataclass
class QueryBook:
    """Collects questions: swept spheres (``hit``), segment distances (``distance``)
    and points (``inside``); each ``ask_*`` returns the question's index."""

    _hit: list[tuple[np.ndarray, np.ndarray, float]] = field(default_factory=list)
    _distance: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # blocks
    _n_distance: int = 0
    _inside: list[np.ndarray] = field(default_factory=list)
    _dist_cap_m: float = 0.0

    def ask_hit(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> int:
        self._hit.append((a, b, float(radius_m)))
        return len(self._hit) - 1

    def ask_distances(self, a: np.ndarray, b: np.ndarray, below_m: float = math.inf) -> np.ndarray:
        """The distances from ``a`` to the wood of the segments ``a -> b[i]``; their
        indices. Each is needed exactly only when it is below ``below_m``: the book's
        distances are measured below the largest ``below_m`` asked and answered ``inf``
        from there on."""
        ends = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        starts = np.broadcast_to(np.asarray(a, dtype=np.float64).reshape(-1, 3), ends.shape)
        self._distance.append((starts, ends))
        first = self._n_distance
        self._n_distance += len(ends)
        self._dist_cap_m = max(self._dist_cap_m, float(below_m))
        return np.arange(first, self._n_distance, dtype=np.int64)

    def ask_inside(self, xyz: np.ndarray) -> int:
        self._inside.append(xyz)
        return len(self._inside) - 1

    def queries(self) -> Queries:
        def points(rows: list[Any], j: int) -> np.ndarray:
            return np.array([r[j] for r in rows], dtype=np.float64).reshape(-1, 3)

        def blocks(rows: list[Any], j: int) -> np.ndarray:
            if not rows:
                return np.zeros((0, 3))
            return np.concatenate([r[j] for r in rows]).astype(np.float64).reshape(-1, 3)

        return Queries(
            points(self._hit, 0),
            points(self._hit, 1),
            np.array([h[2] for h in self._hit], dtype=np.float64),
            blocks(self._distance, 0),
            blocks(self._distance, 1),
            np.array(self._inside, dtype=np.float64).reshape(-1, 3),
            # a cap beyond the grids' default gains nothing: then every distance is measured
            self._dist_cap_m if self._distance and self._dist_cap_m <= DISTANCE_CAP_M else math.inf,
        )


@dataclass(frozen=True)
class Queries:
    """Every question as arrays: swept spheres ``hit_a -> hit_b`` of ``hit_r``, segments
    ``dist_a -> dist_b``, points ``points``. Distances of at least ``dist_cap_m`` are
    answered ``inf``, unmeasured (``inf``: every distance measured)."""

    hit_a: np.ndarray
    hit_b: np.ndarray
    hit_r: np.ndarray
    dist_a: np.ndarray
    dist_b: np.ndarray
    points: np.ndarray
    dist_cap_m: float = math.inf

    def sizes(self) -> tuple[int, int, int]:
        return len(self.hit_a), len(self.dist_a), len(self.points)

    def middles(self) -> np.ndarray:
        """One point per question, hits then distances then points."""
        return np.vstack(
            [(self.hit_a + self.hit_b) / 2, (self.dist_a + self.dist_b) / 2, self.points]
        )

    def take(self, hit: np.ndarray, dist: np.ndarray, inside: np.ndarray) -> Queries:
        return Queries(
            self.hit_a[hit],
            self.hit_b[hit],
            self.hit_r[hit],
            self.dist_a[dist],
            self.dist_b[dist],
            self.points[inside],
            self.dist_cap_m,
        )

    def distances_measured(self) -> Queries:
        """The distance questions alone, every one measured (no cap)."""
        none = np.zeros(0, dtype=np.int64)
        return replace(self.take(none, np.arange(len(self.dist_a)), none), dist_cap_m=math.inf)


@dataclass(frozen=True)
class Answers:
    """One answer per question: touches wood, distance to wood (m), inside wood."""

    hits: np.ndarray
    distances: np.ndarray
    inside: np.ndarray

    def values(self, kind: str, indices: np.ndarray) -> np.ndarray:
        return {"hit": self.hits, "distance": self.distances, "inside": self.inside}[kind][indices]

    def value(self, kind: str, index: int) -> Any:
        if kind == "hit":
            return bool(self.hits[index])
        if kind == "distance":
            return float(self.distances[index])
        return bool(self.inside[index])


@dataclass(frozen=True)
class Task:
    """Some questions (``queries``) and where they are in the whole (``hit``, ``dist``,
    ``inside``: their indices), against the wood ``wood``."""

    wood: WoodIndex
    queries: Queries
    hit: np.ndarray
    dist: np.ndarray
    inside: np.ndarray


def answer_task(task: Task) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The answers to one task's questions (runs on the engine's workers)."""
    q = task.queries
    every = np.vstack([q.hit_a, q.hit_b, q.dist_a, q.dist_b, q.points])
    within = (every.min(axis=0), every.max(axis=0)) if len(every) else None
    reach_m = float(q.hit_r.max()) if len(q.hit_r) else 0.0
    # one grid per piece: filed for the largest sweep and the distance cap (a cap below
    # the default keeps the cells small; unmeasured distances need the default's)
    grow_m = max(reach_m, q.dist_cap_m if math.isfinite(q.dist_cap_m) else DISTANCE_CAP_M)
    with WoodQueries(task.wood, within, reach_m, grow_m) as wood:
        hits, dists = wood.sweeps(
            q.hit_a, q.hit_b, q.hit_r, q.dist_a, q.dist_b, dist_cap_m=q.dist_cap_m
        )
        inside = np.array([wood.inside(p) for p in q.points], dtype=bool)
    return hits, dists, inside


def _home(points: np.ndarray, wood: WoodIndex) -> np.ndarray:
    """The piece whose box centre is nearest (in x, y) to each point (pieces with faces)."""
    from scipy.spatial import cKDTree  # here: the workers need not import it

    live = np.flatnonzero(np.isfinite(wood.lo[:, 0]))
    if len(live) < 2:
        return np.zeros(len(points), dtype=np.int64)
    centres = (wood.lo[live, :2] + wood.hi[live, :2]) / 2.0
    _, nearest = cKDTree(centres).query(points[:, :2])
    return np.asarray(live[nearest], dtype=np.int64)


def make_tasks(queries: Queries, wood: WoodIndex, *, split: bool) -> list[Task]:
    """The questions sorted by the piece nearest their middle (so that a task, and the
    pieces it keeps built, stay in one place) and, with ``split``, cut into tasks of
    ``TASK_QUERIES`` (one task for wood of one piece)."""
    n_hit, n_dist, n_inside = queries.sizes()
    total = n_hit + n_dist + n_inside
    if total == 0:
        return []
    order = np.lexsort((np.arange(total), _home(queries.middles(), wood)))
    size = total
    if split and wood.n_pieces > 1 and wood.layout is not None:
        size = TASK_QUERIES  # workers elsewhere (another cwd) find the file by its full path
        wood = replace(wood, layout=replace(wood.layout, path=wood.layout.path.absolute()))
    tasks = []
    for start in range(0, total, size):
        chunk = order[start : start + size]
        hit = chunk[chunk < n_hit]
        dist = chunk[(chunk >= n_hit) & (chunk < n_hit + n_dist)] - n_hit
        inside = chunk[chunk >= n_hit + n_dist] - n_hit - n_dist
        tasks.append(Task(wood, queries.take(hit, dist, inside), hit, dist, inside))
    return tasks


def answer(
    queries: Queries,
    wood: WoodIndex,
    engine: Engine | None = None,
    *,
    meanwhile: Callable[[], object] | None = None,
) -> Answers:
    """Every answer: in this process without ``engine`` (or when there is one task),
    else on ``engine``. ``meanwhile``: other work of this process, done while the
    engine's workers answer: at once when the engine has handed every task out on the
    call (the local pool says so by ``handed_out``), else once the first answers are
    back (a lazy engine, as Dask's, hands tasks out as it is read); without an engine,
    after the answers."""
    n_hit, n_dist, n_inside = queries.sizes()
    out = Answers(
        np.zeros(n_hit, dtype=bool), np.full(n_dist, np.inf), np.zeros(n_inside, dtype=bool)
    )
    tasks = make_tasks(queries, wood, split=engine is not None)
    if engine is None or len(tasks) <= 1:
        results: Iterator[tuple[int, Any]] = ((i, answer_task(t)) for i, t in enumerate(tasks))
    else:
        results = engine(answer_task, tasks)
    try:
        if meanwhile is not None and getattr(results, "handed_out", False):
            meanwhile()
            meanwhile = None
        for n, (i, (hits, dists, inside)) in enumerate(results):
            task = tasks[i]
            out.hits[task.hit] = hits
            out.distances[task.dist] = dists
            out.inside[task.inside] = inside
            if n == 0 and meanwhile is not None and engine is not None:
                meanwhile()
                meanwhile = None
    finally:  # an error (or Ctrl-C) here stops the engine's work
        close = getattr(results, "close", None)
        if close is not None:
            close()
    if meanwhile is not None:
        meanwhile()
    return out


def answer_measured(
    queries: Queries,
    wood: WoodIndex,
    engine: Engine | None = None,
    *,
    needed: np.ndarray,
    meanwhile: Callable[[], object] | None = None,
) -> Answers:
    """:func:`answer`, and when none of the distances ``needed`` (indices) came out below
    the queries' cap, every distance measured after all (a second round): the least of
    ``needed`` is then exact either way."""
    out = answer(queries, wood, engine, meanwhile=meanwhile)
    if len(needed) and not np.isfinite(out.distances[needed]).any():
        exact = answer(queries.distances_measured(), wood, engine)
        out = replace(out, distances=exact.distances)
    return out


def resolve(pending: list[Pending], answers: Answers) -> list[Finding]:
    """The findings of ``pending``, in order, each :class:`Later` given its answer."""
    found = []
    for item in pending:
        if isinstance(item, Later):
            made = item.make(answers.value(item.kind, item.index))
            if made is not None:
                found.append(made)
        elif isinstance(item, LaterAll):
            found.extend(item.make(answers.values(item.kind, item.indices)))
        else:
            found.append(item)
    return found
