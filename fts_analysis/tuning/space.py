"""The free parameters of a tune: ``--free KEY=LO:HI`` over any numeric case key a sweep
accepts (``KEY[i]`` for one component or diagonal entry, ``KEY*`` for one factor on a whole
vector or matrix key), each searched linearly or, with ``--log KEY``, on a log scale.

The search runs in the unit box: coordinate u in [0, 1] of a parameter is LO + u (HI - LO),
or LO (HI / LO)^u on a log scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fts_analysis.case.overrides import (
    document_at,
    key_shape,
    parse_key,
    validated,
    value_of,
)
from fts_analysis.errors import CaseError, clip


@dataclass(frozen=True)
class FreeParameter:
    """One free parameter: ``label`` as the user wrote it (``position_controller.p[0]``,
    ``impedance.inertia*``), the key it sets, its box [low, high] and its scale. ``factor``:
    one factor on every entry of the key; ``whole``: an integer key (rounded)."""

    label: str
    section: str
    key: str
    index: int | None
    low: float
    high: float
    log: bool = False
    factor: bool = False
    whole: bool = False

    @property
    def dotted(self) -> str:
        return f"{self.section}.{self.key}"

    def value(self, u: float) -> float:
        """The parameter's value at unit coordinate ``u`` (clipped to [0, 1])."""
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            value = self.low * (self.high / self.low) ** u
        else:
            value = self.low + u * (self.high - self.low)
        value = min(max(value, self.low), self.high)  # no rounding past the box
        return float(round(value)) if self.whole else value

    def unit(self, value: float) -> float:
        """The unit coordinate of ``value`` (inverse of ``value``), clipped to [0, 1]."""
        if self.log:
            u = math.log(value / self.low) / math.log(self.high / self.low)
        else:
            u = (value - self.low) / (self.high - self.low)
        return min(max(u, 0.0), 1.0)

    def start(self, doc: dict) -> float:
        """The value the case itself gives (after --set): 1 for a factor, NaN if unset."""
        return 1.0 if self.factor else value_of(doc, self.section, self.key, self.index)


def parse_free(texts: list[str], log_keys: list[str] | tuple, doc: dict) -> tuple:
    """Every ``--free`` of a tune against a validated case document, with its ``--log``
    keys; CaseError (one line, naming the option) for an unknown key, LO >= HI, a log range
    that is not positive, a key freed twice or a box outside the key's allowed range."""
    if not texts:
        raise CaseError("--free: give at least one free parameter, e.g. "
                        "--free \"position_controller.p[0]=300:50000\"", key="--free")
    labels = [text.split("=", 1)[0].strip() for text in texts]
    for key in log_keys:
        if key not in labels:
            raise CaseError(f"--log '{clip(key)}': not a free parameter (free: "
                            f"{', '.join(labels)})", key="--log")
    free = tuple(_parse_one(text, doc, tuple(log_keys)) for text in texts)
    _check_distinct(free)
    for parameter in free:
        for end in (parameter.low, parameter.high):
            validated(document_at(doc, (parameter,), (end,)),
                      f"--free '{parameter.label}' at {end:g}")
    return free


def _parse_one(text: str, doc: dict, log_keys: tuple) -> FreeParameter:
    where = f"--free '{clip(text)}'"
    if "=" not in text:
        raise CaseError(f"{where}: expected KEY=LO:HI, KEY[i]=LO:HI or KEY*=LO:HI",
                        key="--free")
    label, spec = (part.strip() for part in text.split("=", 1))
    factor = label.endswith("*")
    section, key, index = parse_key(where, label.removesuffix("*"), doc, whole=factor)
    low, high = _box(where, spec)
    log = label in log_keys
    if log and low <= 0:
        raise CaseError(f"{where}: --log needs LO > 0 and HI > 0, got {low:g} and {high:g}",
                        key="--free")
    whole = not factor and key_shape(doc, f"{section}.{key}") == "integer"
    if whole and (low != round(low) or high != round(high)):
        raise CaseError(f"{where}: '{section}.{key}' takes whole numbers; LO and HI must be "
                        "whole numbers", key="--free")
    return FreeParameter(label, section, key, index, low, high, log, factor, whole)


def _box(where: str, spec: str) -> tuple[float, float]:
    parts = spec.split(":")
    if len(parts) != 2:
        raise CaseError(f"{where}: expected LO:HI after '='", key="--free")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise CaseError(f"{where}: LO and HI must be numbers, got '{clip(parts[0], 40)}' and "
                        f"'{clip(parts[1], 40)}'", key="--free") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise CaseError(f"{where}: LO and HI must be finite", key="--free")
    if low >= high:
        raise CaseError(f"{where}: LO = {low:g} >= HI = {high:g}; expected LO < HI",
                        key="--free")
    return low, high


def _check_distinct(free: tuple) -> None:
    """No key freed twice: not the same label, nor a factor and an entry of one key."""
    seen: dict = {}
    for parameter in free:
        claim = (parameter.dotted, "*" if parameter.factor else parameter.index)
        others = [label for (dotted, index), label in seen.items()
                  if dotted == claim[0] and (index == claim[1] or "*" in (index, claim[1]))]
        if others:
            raise CaseError(f"--free '{parameter.label}': the key is already freed by "
                            f"'{others[0]}'; free each key or entry once", key="--free")
        seen[claim] = parameter.label


