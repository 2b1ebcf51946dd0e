"""The one exception family of orchard.

Every error a user can cause is an :class:`OrchardError`. Its message is one
line a grower can act on; the CLI prints it to stderr and exits with code 2.
"""

from __future__ import annotations

from pathlib import Path


class OrchardError(Exception):
    """Base class of every error orchard raises on purpose."""


class InputError(OrchardError):
    """Bad input: a file that is missing, malformed or holds impossible values.

    The message names the file (when there is one) and the problem, e.g.
    ``worlds/x.toml: rows.count must be a positive integer, got -3``.
    """

    def __init__(self, problem: str, source: str | Path | None = None) -> None:
        self.problem = problem
        self.source = None if source is None else str(source)
        super().__init__(problem if self.source is None else f"{self.source}: {problem}")


class PlanningError(OrchardError):
    """The planner cannot produce a plan for valid input (e.g. no feasible move)."""
