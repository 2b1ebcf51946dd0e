"""Collision-aware layer: exact shoulder sweeps, OMPL detours, free zone centres, arm reach.

Everything takes plain numpy arrays (capsules ``p0 (b, 3), p1 (b, 3), radius (b,)``
and/or a mesh ``vertices (v, 3), faces (f, 3)``), never ``Tree`` objects, so worker
processes can rebuild scenes from arrays. No FCL or OMPL object lives in a module
global or crosses a process boundary.
"""

from orchard.collision.capsules import (
    CapsuleChecker,
    point_segment_distance,
    segment_segment_distance,
)
from orchard.collision.centers import CenterFix, relocate_center
from orchard.collision.detour import ompl_seed, plan_detour
from orchard.collision.inside import MeshInside
from orchard.collision.interfaces import Checker, MotionChecker, RadiusChecker, StateChecker
from orchard.collision.move import Move, polyline_length
from orchard.collision.moves import MovePlanner
from orchard.collision.reach import reachable_from
from orchard.collision.scene import FclScene

__all__ = [
    "CapsuleChecker",
    "CenterFix",
    "Checker",
    "FclScene",
    "MeshInside",
    "MotionChecker",
    "Move",
    "MovePlanner",
    "RadiusChecker",
    "StateChecker",
    "ompl_seed",
    "plan_detour",
    "point_segment_distance",
    "polyline_length",
    "reachable_from",
    "relocate_center",
    "segment_segment_distance",
]
