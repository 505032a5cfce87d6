"""Stability margins as the first loss of stability along one parameter.

Stability need not be monotone in a design parameter (paper-L at 1 kHz loses it at a delay of
18 samples and regains it at 24), so a margin is the last value reached from the design's own
by a geometric scan that stays stable, refined by bisection inside the step where it is lost.
"""

from __future__ import annotations

import math
from typing import Callable


def first_loss(stable_at: Callable[[float], bool], start: float, limit: float, ratio: float,
               tolerance: float) -> float | None:
    """The last stable value on the way from ``start`` (assumed stable) towards ``limit``.

    Steps multiply by ``ratio`` (> 1 upwards, < 1 downwards); the crossing found is bisected
    geometrically to ``tolerance`` relative. None where every step up to ``limit`` is stable.
    A stable pocket narrower than one step may be passed over.
    """
    def beyond(value: float) -> bool:
        return value >= limit if ratio > 1 else value <= limit

    stable = start
    while not beyond(stable):
        trial = min(stable * ratio, limit) if ratio > 1 else max(stable * ratio, limit)
        if not stable_at(trial):
            break
        stable = trial
    else:
        return None
    lost = trial
    while abs(math.log(lost / stable)) > math.log1p(tolerance):
        middle = math.sqrt(stable * lost)
        stable, lost = (middle, lost) if stable_at(middle) else (stable, middle)
    return stable
