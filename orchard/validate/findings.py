"""What the validator reports."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Finding:
    """One broken rule: ``kind`` (coverage, reach, move, collision, row, timing, safety,
    metrics, format), where it is (a robot, step, apple or zone id) and what is wrong."""

    kind: str
    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.where}: {self.message}"
