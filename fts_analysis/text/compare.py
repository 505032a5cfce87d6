"""Two ``analyze --json`` results compared, for a CI gate against a stored baseline.

A regression is a check that passed in BASE and fails in NEW, a check that NEW lacks, or a
margin or requirement value that got worse by more than ``tolerance`` relative to BASE's size:
``margin``, ``ratio`` and ``min_eig`` are better when larger; ``error``, ``max_real_eig`` and
``max_abs_eigenvalue`` when smaller. A check that fails in BASE and passes in NEW is listed
as an improvement.
"""

from __future__ import annotations

from dataclasses import dataclass, field

DEFAULT_TOLERANCE = 0.05  # relative change of a margin that counts as worse
HIGHER_IS_BETTER = ("margin", "ratio", "min_eig")
LOWER_IS_BETTER = ("error", "max_real_eig", "max_abs_eigenvalue")
TINY = 1e-300


@dataclass(frozen=True)
class Comparison:
    """Lines of what changed; ``regressed``: the gate's verdict (exit 1)."""

    verdict_changes: list = field(default_factory=list)
    worse: list = field(default_factory=list)
    better: list = field(default_factory=list)

    @property
    def regressed(self) -> bool:
        return any(c["regression"] for c in self.verdict_changes) or bool(self.worse)

    def to_json_dict(self) -> dict:
        return {"regressed": self.regressed, "verdict_changes": self.verdict_changes,
                "worse": self.worse, "better": self.better}


def _checks(result: dict) -> dict:
    return {c["name"]: c for c in result.get("checks", [])}


def _direction(key: str) -> int:
    return 1 if key in HIGHER_IS_BETTER else -1 if key in LOWER_IS_BETTER else 0


def compare_results(base: dict, new: dict, tolerance: float = DEFAULT_TOLERANCE) -> Comparison:
    """The comparison of two results' JSON objects (the ``checks`` lists of analyze --json)."""
    old, now = _checks(base), _checks(new)
    comparison = Comparison()
    for name, check in old.items():
        after = now.get(name)
        if after is None:
            comparison.verdict_changes.append({"check": name, "base": check["passed"],
                                               "new": None, "regression": True})
            continue
        if check["passed"] != after["passed"]:
            comparison.verdict_changes.append({"check": name, "base": check["passed"],
                                               "new": after["passed"],
                                               "regression": bool(check["passed"])})
        for key, value in check.get("values", {}).items():
            sign, other = _direction(key), after.get("values", {}).get(key)
            if not sign or not _number(value) or not _number(other):
                continue
            change = sign * (other - value) / max(abs(value), TINY)
            row = {"check": name, "value": key, "base": value, "new": other,
                   "relative_change": change}
            if change < -tolerance:
                comparison.worse.append(row)
            elif change > tolerance:
                comparison.better.append(row)
    return comparison


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def comparison_text(comparison: Comparison, tolerance: float) -> str:
    """The lines ``compare`` prints."""
    lines = []
    for c in comparison.verdict_changes:
        word = lambda v: "missing" if v is None else "pass" if v else "FAIL"  # noqa: E731
        tag = "REGRESSION" if c["regression"] else "improved"
        lines.append(f"{tag}: {c['check']}: {word(c['base'])} -> {word(c['new'])}")
    for row in comparison.worse:
        lines.append(f"WORSE: {row['check']}.{row['value']}: {row['base']:.6g} -> "
                     f"{row['new']:.6g} ({100 * -row['relative_change']:.3g} % worse, "
                     f"tolerance {100 * tolerance:g} %)")
    for row in comparison.better:
        lines.append(f"better: {row['check']}.{row['value']}: {row['base']:.6g} -> "
                     f"{row['new']:.6g}")
    verdict = "regression" if comparison.regressed else "no regression"
    lines.append(f"compare: {verdict} (tolerance {100 * tolerance:g} %)")
    return "\n".join(lines)
