"""The text of ``tune``: what was searched, whether a design passes, a before/after table of
the free parameters and of every check (its verdict and slack), the binding checks, and the
objective before and after."""

from __future__ import annotations

from fts_analysis.analysis.verdict import slack
from fts_analysis.text.layout import duration
from fts_analysis.tuning.result import TuneResult


def _number(value) -> str:
    return "-" if value is None or value != value else f"{value:.6g}"


def _state(check) -> str:
    if check is None:
        return "-"
    room = slack(check)
    word = "pass" if check.passed else "FAIL"
    return word if room is None else f"{word} ({room:+.3g})"


def _table(rows: list[tuple]) -> list[str]:
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(rows[0]))]
    return ["  " + "  ".join(str(c).ljust(w) for c, w in zip(row, widths)).rstrip()
            for row in rows]


def tune_text(result: TuneResult) -> str:
    """The summary ``fts-analyze tune`` prints."""
    goal = result.goal.text + (" over the checks" if result.goal.name is None else "")
    gate = "check --strict" if result.strict else "check"
    lines = [f"tune: {result.after.name or result.after.kind}: {goal}",
             f"searched: {result.evaluations} designs ({result.feasible_evaluations} "
             f"passing {gate}) in {duration(result.seconds)}, seed {result.seed}"]
    if result.found:
        lines.append(f"found: a design {gate} passes (verdict: {result.verdict.upper()})")
    else:
        lines.append(f"found: none; {gate} passes no design searched. The least violating "
                     f"one violates: {', '.join(result.violated)}")
    lines += ["", "free parameters:"]
    rows = [("key", "before", "after", "box")]
    for parameter, start, best in zip(result.free, result.start, result.best):
        scale = " log" if parameter.log else ""
        rows.append((parameter.label, _number(start), _number(best),
                     f"[{parameter.low:g}, {parameter.high:g}]{scale}"))
    lines += _table(rows)
    before = {c.name: c for c in result.before.checks}
    after = {c.name: c for c in result.after.checks}
    rows = [("check (slack)", "before", "after", "")]
    for name in dict.fromkeys([*before, *after]):
        rows.append((name, _state(before.get(name)), _state(after.get(name)),
                     "binding" if name in result.binding else ""))
    lines += ["", "checks:", *_table(rows)]
    lines += ["", f"objective ({result.goal.label}): {_number(result.objective_before)} -> "
              f"{_number(result.objective)}",
              f"verdict: {result.before.verdict.upper()} -> {result.after.verdict.upper()}"]
    for warning in result.after.warnings:
        lines.append(f"  warning {warning.name}: {warning.detail}")
    return "\n".join(lines)
