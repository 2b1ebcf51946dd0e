"""The hand-built plan every field test starts from (planned once per session)."""

from __future__ import annotations

import pytest
from field_plans import Written, write_two_trees

from orchard.fleet.robot import Robot


@pytest.fixture(scope="session")
def two(tmp_path_factory: pytest.TempPathFactory, ur5: Robot) -> Written:
    return write_two_trees(tmp_path_factory.mktemp("two") / "plan", ur5)
