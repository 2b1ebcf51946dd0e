"""Optional libraries of the exporters: imported on demand, a missing one named with its fix."""

from __future__ import annotations

import importlib
from types import ModuleType

from orchard.errors import OrchardError

# extra -> the pip packages it installs (pyproject's [project.optional-dependencies])
EXTRAS = {"view": "rerun-sdk", "ros": "mcap mcap-ros2-support"}


class MissingExtraError(OrchardError):
    """An exporter's optional library is not installed."""


def require(module: str, extra: str) -> ModuleType:
    """``import module``, or :class:`MissingExtraError` naming ``pip install 'orchard[extra]'``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(
            f"{module} is not installed; install it with: pip install 'orchard[{extra}]' "
            f"(or: pip install {EXTRAS[extra]})"
        ) from None
