"""Session fixture of the engine tests: the demo world and its serial plan."""

from __future__ import annotations

from typing import Any

import pytest


@pytest.fixture(scope="session")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Any:
    from engine_reference import build_reference  # the toy tests need no pipeline

    return build_reference(tmp_path_factory.mktemp("serial") / ".trees")
