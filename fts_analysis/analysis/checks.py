"""Named design checks. The CLI's exit code, the JSON and the report verdict all read one list."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Check:
    """One pass/fail condition with the numbers behind it.

    ``values`` holds plain floats (or lists of floats) keyed by what they are, e.g. ``margin``.
    """

    name: str
    passed: bool
    detail: str
    values: dict = field(default_factory=dict)

    def to_json_dict(self) -> dict:
        return {"name": self.name, "passed": bool(self.passed), "detail": self.detail,
                "values": self.values}


def all_passed(checks: list[Check] | tuple[Check, ...]) -> bool:
    """True when every check passed."""
    return all(c.passed for c in checks)


def failed(checks: list[Check] | tuple[Check, ...]) -> list[Check]:
    """The checks that did not pass, in order."""
    return [c for c in checks if not c.passed]
