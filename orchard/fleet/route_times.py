"""One route's arrival and departure times around committed intervals, compiled (numba).

The timing :func:`orchard.fleet.schedule._route_times` describes, step by step: a
robot leaves when its work is done (or at its ``lower`` limit), arrives after the
drive, and waits where it is for whatever a committed interval near its next spot
demands; when it cannot leave its spot in time for a robot arriving nearby, it goes
back one step. A fast path times a window of steps at once (a running sum, the same
sums in the same order as step by step) and accepts every step up to the first one
that touches a committed interval or its lower limit. The scheduler calls this
thousands of times per split (every route of every schedule the search tries, and
again after each aisle conflict), so it runs compiled; ``tests/fleet/route_times_reference.py``
keeps the Python it was, and the tests hold the two to the same floats.
"""

from __future__ import annotations

import numba
import numpy as np

DEADLINE_SLACK_S = 1e-6  # a route is given up only when surely later than its deadline
FIRST_WINDOW = 8  # steps checked at once by the fast path after a wait
MAX_WINDOW = 512


@numba.njit(cache=True, nogil=True)
def _earliest(x: float, length: float, y0: np.ndarray, y1: np.ndarray, lo: int, hi: int) -> float:
    """Earliest ``t >= x`` with ``[t, t + length]`` overlapping none of the intervals
    ``y0[lo:hi], y1[lo:hi]``: any feasible ``t`` is at or after the end of every
    interval ``[x, x + length]`` overlaps, so jumping to the latest such end loses
    nothing."""
    while True:
        found = False
        latest = 0.0
        for p in range(lo, hi):
            if x < y1[p] and y0[p] < x + length:
                latest = y1[p] if not found else max(latest, y1[p])
                found = True
        if not found:
            return x
        x = latest


@numba.njit(cache=True, nogil=True)
def route_times(
    drive: np.ndarray,
    service: np.ndarray,
    lower: np.ndarray,
    p_step: np.ndarray,
    p_y0: np.ndarray,
    p_y1: np.ndarray,
    p_ptr: np.ndarray,
    deadline_s: float,
) -> tuple[bool, np.ndarray, np.ndarray]:
    """``(ok, arrive, leave)`` of a route's ``n`` steps: ``drive[i]`` into step ``i``,
    ``service[i]`` there, departures no earlier than ``lower[i]`` (changed in place
    where the robot goes back a step); the committed intervals near step ``i`` are
    ``p_y0[p], p_y1[p]`` for ``p`` in ``p_ptr[i]:p_ptr[i + 1]`` (``p_step[p] == i``).
    ``ok`` is False once the route cannot end before ``deadline_s``."""
    n = drive.shape[0]
    arrive = np.zeros(n)
    leave = np.zeros(n)
    # rest[i]: the route's time from arriving at step i to its end, without waits
    rest = np.empty(n)
    acc = 0.0
    for i in range(n - 1, -1, -1):
        acc += drive[i] + service[i]
        rest[i] = acc - drive[i]
    window = FIRST_WINDOW
    x = np.empty(MAX_WINDOW)
    rdy = np.empty(MAX_WINDOW)
    i = 0
    while i < n:
        ready = arrive[i - 1] + service[i - 1] if i else 0.0
        if lower[i] <= ready:
            j = min(n, i + window)
            run = ready
            for t in range(j - i):
                rdy[t] = run
                run += drive[i + t]
                x[t] = run
                run += service[i + t]
            first = j - i
            for p in range(p_ptr[i], p_ptr[j]):
                k = p_step[p] - i
                if k < first and p_y0[p] < x[k] + service[i + k] and x[k] < p_y1[p]:
                    first = k
            for t in range(first):
                if lower[i + t] > rdy[t]:
                    first = t
                    break
            for t in range(first):
                arrive[i + t] = x[t]
                leave[i + t] = rdy[t]
            i += first
            if i == j:
                window = min(2 * window, MAX_WINDOW)
                continue
            window = FIRST_WINDOW
            ready = arrive[i - 1] + service[i - 1] if i else 0.0
        go = max(ready, lower[i])
        x_i = go + drive[i]
        if p_ptr[i + 1] > p_ptr[i]:
            later = _earliest(x_i, service[i], p_y0, p_y1, p_ptr[i], p_ptr[i + 1])
            if later != x_i:
                go = max(go, later - drive[i])
            x_i = later
        if i >= 1:
            # Standing on at the previous spot until ``go``: the first interval near it
            # that starts after the work there ends is a deadline.
            found = False
            b0 = 0.0
            b1 = 0.0
            for p in range(p_ptr[i - 1], p_ptr[i]):
                y0, y1 = p_y0[p], p_y1[p]
                if y0 >= ready and y1 > arrive[i - 1]:
                    if not found or y0 < b0 or (y0 == b0 and y1 < b1):
                        b0, b1 = y0, y1
                    found = True
            if found and go > b0:
                lower[i - 1] = max(lower[i - 1], b1 - drive[i - 1])
                i -= 1
                continue
        arrive[i] = x_i
        leave[i] = go
        if x_i + rest[i] > deadline_s + DEADLINE_SLACK_S:
            return False, arrive, leave
        i += 1
    return True, arrive, leave
