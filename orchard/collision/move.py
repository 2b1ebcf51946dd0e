"""The result of planning one shoulder move, and small polyline helpers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STATUSES = ("straight", "detour", "infeasible")


def polyline_length(path: np.ndarray) -> float:
    """Sum of segment lengths of a ``(p, 3)`` polyline."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


@dataclass(frozen=True, eq=False)
class Move:
    """A shoulder move from ``path[0]`` to ``path[-1]``.

    ``path``: ``(p, 3)`` waypoints, start and goal inclusive (``p >= 2``).
    ``length_m``: polyline length (``inf`` when infeasible).
    ``status``: ``"straight"`` (the segment is free), ``"detour"`` (an OMPL path,
    every segment re-checked exactly) or ``"infeasible"`` (no free path found;
    ``path`` is then just ``[start, goal]`` and must not be driven).
    """

    path: np.ndarray
    length_m: float
    status: str

    def __post_init__(self) -> None:
        p = np.array(self.path, dtype=np.float64).reshape(-1, 3)
        if len(p) < 2:
            raise ValueError(f"a move needs at least 2 waypoints, got {len(p)}")
        if self.status not in STATUSES:
            raise ValueError(f"move status must be one of {STATUSES}, got {self.status!r}")
        p.setflags(write=False)
        object.__setattr__(self, "path", p)
        object.__setattr__(self, "length_m", float(self.length_m))

    @property
    def feasible(self) -> bool:
        return self.status != "infeasible"

    @staticmethod
    def straight(a: np.ndarray, b: np.ndarray) -> Move:
        p = np.stack([np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)])
        return Move(p, polyline_length(p), "straight")

    @staticmethod
    def infeasible(a: np.ndarray, b: np.ndarray) -> Move:
        p = np.stack([np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)])
        return Move(p, float("inf"), "infeasible")
