"""Property-based: random apple CSVs and parameter TOMLs give a result or an InputError,
never any other exception (deterministic examples, so CI is stable)."""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchard.errors import InputError
from orchard.params import PlanParams
from orchard.world import load_apples_csv
from orchard.world.loaders import APPLE_RADIUS_RANGE_M

SETTINGS = settings(
    derandomize=True,
    max_examples=300,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)

_NUMBER = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32).map(repr),
    st.integers(-10_000, 10_000).map(str),
    st.sampled_from(["1,5", "0.04", "-0", "1e400", "nan", "", " ", "x", "1.2.3", "+.5"]),
)
_SEP = st.sampled_from([",", ", ", ";", "\t", " ", "  "])
_HEADER = st.sampled_from(
    ["", "x,y,z\n", "x;y;z;r\n", "X Y Z Diameter_cm\n", "x,y,z,id\n", "z,x,y,d,r\n", "#c\n"]
)


@st.composite
def csv_text(draw: Any) -> str:
    sep = draw(_SEP)
    rows = draw(
        st.lists(st.lists(_NUMBER, min_size=0, max_size=5).map(sep.join), min_size=0, max_size=8)
    )
    return draw(_HEADER) + "\n".join(rows) + draw(st.sampled_from(["", "\n", "\r\n"]))


@SETTINGS
@given(text=csv_text(), units=st.sampled_from(["m", "cm", "mm", "ft", "in"]))
def test_random_csv_gives_apples_or_one_input_error(text: str, units: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "apples.csv"
        path.write_text(text, encoding="utf-8")
        try:
            xyz, radius = load_apples_csv(path, units=units)
        except InputError as exc:
            assert "\n" not in str(exc) and "apples.csv" in str(exc)
            return
    assert xyz.ndim == 2 and xyz.shape[1] == 3 and len(xyz) == len(radius) > 0
    assert np.all(np.isfinite(xyz))
    lo, hi = APPLE_RADIUS_RANGE_M
    assert np.all((radius >= lo) & (radius <= hi))
    assert len(np.unique(xyz, axis=0)) == len(xyz)


_FIELDS = [
    "beta_m",
    "zoning",
    "seed",
    "fleet",
    "ompl_budget_checks",
    "tour_effort",
    "stem_allowance_m",
    "move_margin_m",
    "colour",
]
_VALUE = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["cover", "hopp"]),
    st.lists(st.integers(0, 3), max_size=3),
)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return json.dumps(value)


@SETTINGS
@given(
    table=st.dictionaries(st.sampled_from(_FIELDS), _VALUE, max_size=4),
    section=st.booleans(),
)
def test_random_params_toml_gives_params_or_one_input_error(
    table: dict[str, Any], section: bool
) -> None:
    text = ("[plan]\n" if section else "") + "".join(
        f"{k} = {_toml_value(v)}\n" for k, v in table.items()
    )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "params.toml"
        path.write_text(text, encoding="utf-8")
        try:
            params = PlanParams.from_toml(path)
        except InputError as exc:
            assert "\n" not in str(exc) and "params.toml" in str(exc)
            return
    assert "colour" not in table
    for name, value in table.items():
        assert not isinstance(value, bool | list)
        stored = getattr(params, name)
        assert stored == (float(value) if isinstance(stored, float) else value)
