"""The field at T: done apples, robots' places and when they can move."""

from __future__ import annotations

import numpy as np
import pytest
from field_plans import Written

from orchard.errors import InputError
from orchard.field.events import Event
from orchard.field.state import field_state


def _robot(state, rid):  # type: ignore[no-untyped-def]
    return next(r for r in state.robots if r.id == rid)


def test_places_and_ready_times(two: Written) -> None:
    events = [
        Event(5.0, "r1", "down"),
        Event(10.0, "r0", "picked", "t0-a1"),
        Event(12.0, "r0", "missing", "t0-a3"),
        Event(15.0, "r0", "failed", "t0-a2"),
        Event(30.0, "r1", "up"),
        Event(40.0, "r0", "picked", "t0-a2"),
    ]
    state = field_state(two.data, events, 20.0)
    assert [(d.apple, d.event) for d in state.done] == [("t0-a1", "picked"), ("t0-a3", "missing")]
    assert state.changed_trees == {"t0"}
    r0, r1 = _robot(state, "r0"), _robot(state, "r1")
    # r0 stands at the centre of t0-z0; its way out ends at the side's access point.
    zone = next(z for z in two.data["zones"] if z["id"] == "t0-z0")
    step = two.data["robots"][0]["route"][0]
    np.testing.assert_allclose(r0.lead_in[0], zone["center"])
    np.testing.assert_allclose(r0.lead_in[-1][:2], step["base"])
    assert r0.ready_s == 20.0
    # r1 has no apple event: where the plan started it; down at 20 s, up at 30 s.
    np.testing.assert_allclose(r1.lead_in, [two.data["robots"][1]["depot"]])
    assert r1.ready_s == 30.0 and r1.down_s == ((5.0, 30.0),)
    later = field_state(two.data, events, 35.0)
    assert _robot(later, "r1").ready_s == 35.0 and _robot(later, "r1").down_s == ()
    gone = field_state(two.data, events[:2], 20.0)
    assert _robot(gone, "r1").ready_s is None


def test_an_apple_of_another_route_leaves_the_robot_nowhere(two: Written) -> None:
    with pytest.raises(InputError, match="not on its route"):
        field_state(two.data, [Event(1.0, "r0", "picked", "t1-a0", line=1)], 5.0)
