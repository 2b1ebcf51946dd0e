"""Protocols that decouple planning from collision checking (OMPL style).

A planner only asks two questions: is a shoulder sphere at ``xyz`` clear of wood
(:class:`StateChecker`), and is the sphere swept along ``a -> b`` clear of wood
(:class:`MotionChecker`). Any object with these methods can drive the planners,
e.g. :class:`~orchard.collision.capsules.CapsuleChecker` (pure numpy) or
:class:`~orchard.collision.scene.FclScene` (python-fcl).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class StateChecker(Protocol):
    """Answers whether a sphere of the checker's radius at ``xyz`` touches no wood."""

    def point_free(self, xyz: np.ndarray) -> bool: ...


@runtime_checkable
class MotionChecker(Protocol):
    """Answers whether a sphere of the checker's radius swept along ``a -> b`` touches no wood."""

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool: ...


@runtime_checkable
class Checker(StateChecker, MotionChecker, Protocol):
    """Both questions: what the move planners need."""


@runtime_checkable
class RadiusChecker(Protocol):
    """Sweeps a sphere of any given radius along a segment (the arm check)."""

    def segment_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> bool: ...

    def segments_free_radius(self, a: np.ndarray, b: np.ndarray, radius_m: float) -> np.ndarray:
        """``(n,)`` bools: ``segment_free_radius`` of each ``a[i] -> b[i]``."""
        ...
