"""An interrupt raised during an FCL broad-phase query is not swallowed by FCL."""

from __future__ import annotations

import numpy as np
import pytest

import orchard.collision.scene as scene_module
from orchard.collision import FclScene


def test_interrupt_inside_the_broadphase_callback_reaches_the_caller(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    scene = FclScene(
        np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), np.array([0.1]), sphere_radius_m=0.1
    )
    a, b = np.array([-1.0, 0.0, 0.5]), np.array([1.0, 0.0, 0.5])

    def interrupted(*args: object, **kwargs: object) -> int:
        raise KeyboardInterrupt

    with monkeypatch.context() as patch:
        patch.setattr(scene_module.fcl, "collide", interrupted)
        with pytest.raises(KeyboardInterrupt):
            scene.segment_free(a, b)
    # the scene still answers correctly afterwards
    assert not scene.segment_free(a, b)
    assert scene.segment_free(a + [0.0, 1.0, 0.0], b + [0.0, 1.0, 0.0])
