"""Durations typed by users: ``2h``, ``1h30min``, ``90m``, ``2d``, ``45s`` or plain seconds.

One parser for every option that takes a time (``orchard simulate --until``/``--down``,
``orchard replan --at``, ``orchard size --deadline``). A bad one is an
:class:`~orchard.errors.InputError` naming the option.
"""

from __future__ import annotations

import math
import re

from orchard.errors import InputError

_UNITS = {"s": 1.0, "sec": 1.0, "min": 60.0, "m": 60.0, "h": 3600.0, "d": 86400.0}
_PART = r"([0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*(s|sec|min|m|h|d)?"
_DURATION = re.compile(rf"\s*(?:{_PART}\s*)+")


def parse_duration_s(text: str, what: str, *, max_s: float, positive: bool = False) -> float:
    """``text`` as seconds: one or more parts, each a number with a unit (``1h30min``),
    or one plain number of seconds; at most ``max_s``, and above 0 when ``positive``."""
    text = str(text)
    if not _DURATION.fullmatch(text):
        raise InputError(f"{what}: {text!r} is not a time like 2h, 1h30min, 30min or 90s")
    parts = re.findall(_PART, text)
    if len(parts) > 1 and any(not unit for _, unit in parts):
        raise InputError(f"{what}: {text!r}: give every part of a time its unit")
    value = sum(float(n) * _UNITS[unit or "s"] for n, unit in parts)
    if not (math.isfinite(value) and value <= max_s):
        raise InputError(f"{what}: {text!r} is too large")
    if positive and value <= 0.0:
        raise InputError(f"{what}: {text!r} must be longer than 0 s")
    return value
