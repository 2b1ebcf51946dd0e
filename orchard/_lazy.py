"""Lazy package attributes: a package names where each public name lives, and the
module holding it is imported on first use (``PEP 562`` module ``__getattr__``), so
importing the package stays cheap (workers and the CLI load only what they use)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_attributes(
    package: str, where: Mapping[str, str], namespace: dict[str, Any]
) -> Callable[[str], Any]:
    """A module ``__getattr__`` for ``package``: ``name`` comes from the module
    ``where[name]`` (a full module name), imported on first use and then kept in
    ``namespace`` (the package's globals)."""

    def attribute(name: str) -> Any:
        if name in where:
            value = getattr(importlib.import_module(where[name]), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return attribute
