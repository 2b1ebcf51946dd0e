"""While a pool starts, the parent runs tasks from the end of the queue itself: every
task still runs exactly once, with the same result, and errors propagate unchanged."""

from __future__ import annotations

import pytest
from pool_toys import fail_on_last, square_slowly

from orchard.engine.local import pool_map


def test_every_task_runs_once_wherever_it_runs() -> None:
    out = list(pool_map(square_slowly, list(range(40)), 2))
    assert sorted(i for i, _ in out) == list(range(40))
    assert all(value == i * i for i, (value, _) in out)


def test_an_error_in_any_task_propagates_unchanged() -> None:
    with pytest.raises(ValueError, match="task 39 failed"):
        list(pool_map(fail_on_last, list(range(40)), 2))
