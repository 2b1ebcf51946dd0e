"""The plan file written in one pass is byte for byte the text of the plan's dict."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from plan_worlds import stick_block

from orchard.params import PlanParams
from orchard.plan import planfile
from orchard.plan.pipeline import plan_world
from orchard.plan.planfile import dumps_plan, plan_json, plan_to_dict, write_plan_json
from orchard.world import World


@pytest.fixture(scope="module")
def odd_plan(ur5):
    """Three robots for four trees (one may stay idle), an apple far out of reach, a
    tree without apples: empty lists and lists of one item in the text."""
    world = stick_block(2, 2, apples=6, seed=3)
    t0 = world.trees[0]
    far = replace(
        t0,
        apple_xyz=np.vstack([t0.apple_xyz, [[0.0, 0.0, 9.0]]]),
        apple_radius_m=np.append(t0.apple_radius_m, 0.04),
    )
    bare = replace(world.trees[3], apple_xyz=np.zeros((0, 3)), apple_radius_m=np.zeros(0))
    trees = (far, world.trees[1], world.trees[2], bare)
    world = World(world.name, trees, world.rows, world.row_spacing_m, world.tree_spacing_m, 5.0)
    return plan_world(world, ur5, PlanParams(fleet=3))


def test_streamed_text_is_the_dicts_text(odd_plan):
    data = plan_to_dict(odd_plan)
    assert data["unreachable"]
    assert plan_json(odd_plan) == dumps_plan(data)
    assert json.loads(plan_json(odd_plan)) == data


@pytest.mark.parametrize("batch", [1, 2, 3])
def test_batch_boundaries_do_not_change_the_text(odd_plan, monkeypatch, batch):
    expected = dumps_plan(plan_to_dict(odd_plan))
    monkeypatch.setattr(planfile, "BATCH_ITEMS", batch)
    monkeypatch.setattr(planfile, "WRITE_CHUNK_CHARS", 64)
    assert plan_json(odd_plan) == expected


def test_written_file_holds_the_same_bytes(odd_plan, tmp_path):
    path = write_plan_json(odd_plan, tmp_path / "plan.json")
    assert path.read_bytes() == dumps_plan(plan_to_dict(odd_plan)).encode("utf-8")


def test_plan_chunks_are_generated_not_joined(odd_plan):
    chunks = planfile.plan_chunks(odd_plan)
    first = next(chunks)
    assert first.startswith('{\n "format": ')
    assert len(first) < 100


_json = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=6),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=4)
    ),
    max_leaves=20,
)


@given(_json, st.integers(0, 3))
def test_text_is_the_encoders_text_at_any_depth(value, level):
    expected = json.dumps(value, indent=1).replace("\n", "\n" + " " * level)
    assert planfile._text(value, level) == expected


def test_other_kinds_go_through_the_encoder():
    assert planfile._text(np.float64(0.5), 1) == "0.5"
    assert planfile._text({"a": (1, 2)}, 0) == json.dumps({"a": (1, 2)}, indent=1)
    assert planfile._text({1: "x"}, 0) == json.dumps({1: "x"}, indent=1)
