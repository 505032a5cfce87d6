"""Stability margins as the first loss of stability along one parameter.

Stability need not be monotone in a design parameter (paper-L at 1 kHz loses it at a delay of
18 samples and regains it at 24), so a margin is the last value reached from the design's own
by a geometric scan that stays stable, refined by bisection inside the step where it is lost.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

FIRST_CHUNK = 12  # scan steps tested at once by a batched test; each next chunk twice as long


def scan_steps(start: float, limit: float, ratio: float) -> list[float]:
    """The values a scan from ``start`` tests, in order: each the last times ``ratio``
    (> 1 upwards, < 1 downwards), the last one ``limit`` itself."""
    steps, value = [], start
    while (value < limit) if ratio > 1 else (value > limit):
        value = min(value * ratio, limit) if ratio > 1 else max(value * ratio, limit)
        steps.append(value)
    return steps


def first_loss(stable_at: Callable[[float], bool], start: float, limit: float, ratio: float,
               tolerance: float,
               stable_many: Callable[[np.ndarray], np.ndarray] | None = None,
               unstable_start: float | None = None) -> float | None:
    """The last stable value on the way from ``start`` (assumed stable) towards ``limit``.

    Steps multiply by ``ratio`` (> 1 upwards, < 1 downwards); the crossing found is bisected
    geometrically to ``tolerance`` relative. None where every step up to ``limit`` is stable.
    A stable pocket narrower than one step may be passed over. ``stable_many`` (values ->
    bools), where given, tests the scan's steps in growing chunks instead of one by one; it
    must answer as ``stable_at`` does, and the margin is then the same. ``unstable_start``,
    where given, is returned if ``start`` itself is not stable (tested first, with the scan's
    first chunk).
    """
    steps = scan_steps(start, limit, ratio)
    if unstable_start is None:
        lost = _first_unstable(steps, stable_at, stable_many)
    else:
        lost = _first_unstable([start, *steps], stable_at, stable_many)
        if lost == 0:
            return unstable_start
        lost = None if lost is None else lost - 1
    if lost is None:
        return None
    stable, lost = (steps[lost - 1] if lost else start), steps[lost]
    while abs(math.log(lost / stable)) > math.log1p(tolerance):
        middle = math.sqrt(stable * lost)
        stable, lost = (middle, lost) if stable_at(middle) else (stable, middle)
    return stable


def _first_unstable(steps: list[float], stable_at, stable_many) -> int | None:
    """The index of the first step that is not stable, or None."""
    if stable_many is None:
        return next((i for i, value in enumerate(steps) if not stable_at(value)), None)
    done, size = 0, FIRST_CHUNK
    while done < len(steps):
        chunk = np.asarray(steps[done:done + size])
        answers = np.asarray(stable_many(chunk), dtype=bool)
        if not answers.all():
            return done + int(np.argmin(answers))
        done, size = done + chunk.size, 2 * size
    return None
