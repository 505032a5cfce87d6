"""What a case file may contain: every section, key, type and allowed range, per case kind.

Keys may be added here later, never renamed: users' case files and CI scripts depend on them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from fts_analysis.errors import CaseError


@dataclass(frozen=True)
class Number:
    """A real number; ``minimum`` is exclusive when ``strict`` (``positive`` means > 0)."""

    required: bool = True
    default: float | None = None
    minimum: float | None = None
    strict: bool = True
    unit: str = ""

    def validate(self, key: str, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CaseError(f"case key '{key}' = {value!r}: expected a number")
        value = float(value)
        if not math.isfinite(value):
            raise CaseError(f"case key '{key}' = {value}: expected a finite number")
        if self.minimum is not None:
            below = value <= self.minimum if self.strict else value < self.minimum
            if below:
                relation = ">" if self.strict else ">="
                raise CaseError(
                    f"case key '{key}' = {value:g}: must be {relation} {self.minimum:g}"
                )
        return value


def positive(unit: str = "", required: bool = True, default: float | None = None) -> Number:
    return Number(required=required and default is None, default=default, minimum=0.0,
                  strict=True, unit=unit)


def nonnegative(unit: str = "", required: bool = True, default: float | None = None) -> Number:
    return Number(required=required and default is None, default=default, minimum=0.0,
                  strict=False, unit=unit)


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of strings."""

    choices: tuple[str, ...]
    required: bool = False
    default: str | None = None

    def validate(self, key: str, value: Any) -> str:
        if value not in self.choices:
            allowed = ", ".join(f'"{c}"' for c in self.choices)
            raise CaseError(f"case key '{key}' = {value!r}: expected one of {allowed}")
        return value


@dataclass(frozen=True)
class Text:
    """Free text such as a case name."""

    required: bool = False
    default: str | None = None

    def validate(self, key: str, value: Any) -> str:
        if not isinstance(value, str):
            raise CaseError(f"case key '{key}' = {value!r}: expected a string")
        return value


KINDS = ("one-dof",)
TOP_LEVEL = {"kind": Choice(KINDS, required=True), "name": Text(default="")}

ONE_DOF = {
    "robot": {"mass": positive("kg")},
    "impedance": {
        "inertia": positive("kg"),
        "damping": positive("N s/m"),
        "stiffness": positive("N/m"),
    },
    "position_controller": {
        "p": positive("N/m"),
        "d": positive("N s/m", required=False),
        "damping_ratio": positive(required=False),
    },
    "admittance": {"variant": Choice(("basic", "compensated"), default="basic")},
    "load": {
        "force": Number(required=False, default=0.0, unit="N"),
        "step_time": nonnegative("s", default=0.0),
        "duration": positive("s", default=3.0),
    },
}

SCHEMAS = {"one-dof": ONE_DOF}


def _check_keys(given: dict, allowed: dict, unknown: str) -> None:
    """Raise for the first key of ``given`` not in ``allowed``; ``unknown`` formats the name."""
    for key in given:
        if key not in allowed:
            names = ", ".join(sorted(allowed))
            raise CaseError(f"unknown {unknown.format(key=key)}; allowed: {names}")


def validate_document(doc: dict) -> dict:
    """Check a raw case document against its kind's schema and fill in defaults.

    Returns a new nested dict with every value normalised (ints to floats).
    Raises CaseError naming the first offending key.
    """
    if not isinstance(doc, dict):
        raise CaseError("case document: expected a table of sections")
    kind = doc.get("kind")
    if kind is None:
        raise CaseError(f"case key 'kind' is missing; expected one of {', '.join(KINDS)}")
    TOP_LEVEL["kind"].validate("kind", kind)
    schema = SCHEMAS[kind]
    top_keys = {k for k, v in doc.items() if not isinstance(v, dict)}
    _check_keys(dict.fromkeys(top_keys), TOP_LEVEL, "case key '{key}'")
    sections = {k: v for k, v in doc.items() if isinstance(v, dict)}
    _check_keys(sections, schema, f"section [{{key}}] for kind '{kind}'")
    resolved: dict = {"kind": kind, "name": TOP_LEVEL["name"].validate("name", doc.get("name", ""))}
    for section, fields in schema.items():
        given = sections.get(section, {})
        _check_keys(given, fields, f"key '{section}.{{key}}'")
        resolved[section] = {}
        for key, field in fields.items():
            dotted = f"{section}.{key}"
            if key in given:
                resolved[section][key] = field.validate(dotted, given[key])
            elif field.required:
                raise CaseError(f"case key '{dotted}' is missing; it is required for kind '{kind}'")
            elif field.default is not None:
                resolved[section][key] = field.default
    return resolved
