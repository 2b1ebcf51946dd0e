"""The route timing of ``orchard.fleet.schedule`` as it was written in Python, before it
was compiled (``orchard/fleet/route_times.py``): the oracle the compiled one is held to,
step for step and float for float."""

from __future__ import annotations

from typing import Any

import numpy as np

DEADLINE_SLACK_S = 1e-6
FIRST_WINDOW = 8
MAX_WINDOW = 512


def _earliest(x: float, length: float, busy: list[tuple[float, float]]) -> float:
    """Earliest ``t >= x`` with ``[t, t + length]`` overlapping no interval of ``busy``.

    Any feasible ``t`` is at or after the end of every interval that ``[x, x + length]``
    overlaps, so jumping to the latest such end loses nothing."""
    while True:
        ends = [y1 for y0, y1 in busy if x < y1 and y0 < x + length]
        if not ends:
            return x
        x = max(ends)


def route_times_reference(
    route: np.ndarray,
    drive_s: np.ndarray,
    service_s: np.ndarray,
    near: Any,
    stand: np.ndarray,
    deadline_s: float = np.inf,
    floor_s: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Arrival times and departures of one route around the committed ``stand`` intervals;
    None once the route cannot end before ``deadline_s`` (its time so far plus the rest
    of its drives and work without waits reaches it).

    Step by step: a robot leaves when its work is done (or at its ``lower`` limit),
    arrives after the drive, and waits where it is for whatever a committed interval
    near its next spot demands; when it cannot leave its spot in time for a robot
    arriving nearby, it goes back one step (``lower``; ``floor_s``: earliest departures
    given, see :mod:`orchard.fleet.passing`). Most steps need no wait: a
    fast path times a window of steps at once with a running sum (the same sums in
    the same order as step by step, so the same floats) and accepts every step up to
    the first one that touches a committed interval; that step is timed alone."""
    n = len(route)
    arrive, leave = np.zeros(n), np.zeros(n)
    lower = np.zeros(n) if floor_s is None else np.array(floor_s, dtype=np.float64)
    drive, service = np.asarray(drive_s, dtype=np.float64), service_s[route]
    step, other = near.rows(route)
    hit = ~np.isnan(stand[other, 0])
    p_step, intervals = step[hit], stand[other[hit]]
    p_y0, p_y1 = intervals[:, 0], intervals[:, 1]
    p_ptr = np.searchsorted(p_step, np.arange(n + 1))
    # rest[i]: the route's time from arriving at step i to its end, without waits
    rest = np.cumsum((drive + service)[::-1])[::-1] - drive

    def busy(k: int) -> list[tuple[float, float]]:
        lo, hi = int(p_ptr[k]), int(p_ptr[k + 1])
        return list(zip(p_y0[lo:hi].tolist(), p_y1[lo:hi].tolist(), strict=True))

    window = FIRST_WINDOW
    i = 0
    while i < n:
        ready = float(arrive[i - 1] + service[i - 1]) if i else 0.0
        if lower[i] <= ready:
            j = min(n, i + window)
            steps = np.empty(2 * (j - i) + 1)
            steps[0], steps[1::2], steps[2::2] = ready, drive[i:j], service[i:j]
            run = np.cumsum(steps)
            x, rdy = run[1::2], run[0:-1:2]
            lo, hi = int(p_ptr[i]), int(p_ptr[j])
            k = p_step[lo:hi] - i
            clash = (p_y0[lo:hi] < x[k] + service[i:j][k]) & (x[k] < p_y1[lo:hi])
            bad = np.flatnonzero(lower[i:j] > rdy)
            first = min(
                int(k[clash].min()) if clash.any() else j - i, int(bad[0]) if len(bad) else j - i
            )
            arrive[i : i + first], leave[i : i + first] = x[:first], rdy[:first]
            i += first
            if i == j:
                window = min(2 * window, MAX_WINDOW)
                continue
            window = FIRST_WINDOW
            ready = float(arrive[i - 1] + service[i - 1]) if i else 0.0
        go = max(ready, float(lower[i]))
        x_i = go + float(drive[i])
        here = busy(i)
        if here:
            later = _earliest(x_i, float(service[i]), here)
            x_i, go = later, (go if later == x_i else max(go, later - float(drive[i])))
        if i >= 1:
            before = busy(i - 1)
            # Standing on at the previous spot until ``go``: the first interval near it
            # that starts after the work there ends is a deadline.
            after = [(y0, y1) for y0, y1 in before if y0 >= ready and y1 > arrive[i - 1]]
            if after:
                y0, y1 = min(after)
                if go > y0:
                    lower[i - 1] = max(float(lower[i - 1]), y1 - float(drive[i - 1]))
                    i -= 1
                    continue
        arrive[i], leave[i] = x_i, go
        if x_i + rest[i] > deadline_s + DEADLINE_SLACK_S:
            return None
        i += 1
    return arrive, leave
