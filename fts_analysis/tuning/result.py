"""The result of a tune: the design before and after, the objective, the binding checks, and
the tuned case document (``[sources]`` saying ``tune: ...`` for every tuned value)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from fts_analysis.analysis.verdict import slack
from fts_analysis.case.overrides import document_at
from fts_analysis.case.schema import validate_document
from fts_analysis.case.toml_text import case_toml, relative_paths
from fts_analysis.tuning.objective import feasible, objective_of, violation

BINDING_SLACK = 0.05  # a check binds within this slack of its limit (of the smallest slack)


def tuned_document(doc: dict, free: tuple, values, goal, seed: int) -> dict:
    """The validated case document with the free parameters at ``values`` and, for each
    key they set, a ``[sources]`` entry ``tune: ...``."""
    tuned = document_at(doc, free, values)
    sources = dict(tuned.get("sources") or {})
    by_key: dict = {}
    for parameter, value in zip(free, values):
        scale = " (log)" if parameter.log else ""
        by_key.setdefault(parameter.dotted, []).append(
            f"{parameter.label} = {value:.6g} in [{parameter.low:g}, {parameter.high:g}]"
            f"{scale}")
    for dotted, parts in by_key.items():
        sources[dotted] = f"tune: {'; '.join(parts)}; {goal.text}, seed {seed}"
    tuned["sources"] = sources
    return validate_document(tuned)


def binding_checks(result, goal) -> tuple[str, ...]:
    """The checks that bind at a design: those within BINDING_SLACK of their limit, and for
    the default objective those within it of the smallest slack."""
    rooms = {c.name: slack(c) for c in result.checks if c.passed and slack(c) is not None}
    if not rooms:
        return ()
    floor = min(rooms.values()) if goal.name is None else 0.0
    return tuple(name for name, room in rooms.items() if room <= max(floor, 0.0) + BINDING_SLACK)


@dataclass(frozen=True)
class TuneResult:
    """A tune: ``found`` (``check`` passes the tuned design; with ``strict`` without a
    warning), the free parameters (``free``: tuning/space.FreeParameter) at ``start`` (the
    case's own values after --set; a factor starts at 1) and at ``best``, the objective
    before and after, the full analyses ``before`` and ``after`` (AnalysisResult), the
    checks that bind, what the tuned design violates when none was found, the evaluations
    (and how many were feasible), and the tuned case ``document``."""

    found: bool
    goal: object
    strict: bool
    seed: int
    budget: int
    free: tuple
    start: tuple
    best: tuple
    objective: float | None
    objective_before: float | None
    before: object
    after: object
    binding: tuple
    violated: tuple
    evaluations: int
    feasible_evaluations: int
    seconds: float
    document: dict

    @classmethod
    def of(cls, free, goal, strict, seed, budget, before, after, document, start, best,
           evaluations, feasible_count, seconds) -> TuneResult:
        found = feasible(after, strict)
        return cls(found, goal, strict, seed, budget, tuple(free), tuple(start), tuple(best),
                   objective_of(after, goal), objective_of(before, goal), before, after,
                   binding_checks(after, goal) if found else (),
                   () if found else violation(after, strict)[1], evaluations,
                   feasible_count, seconds, document)

    @property
    def verdict(self) -> str:
        return self.after.verdict

    def case_toml(self, folder: Path | None = None) -> str:
        """The tuned case as TOML (robot.urdf relative to ``folder``, the file's folder)."""
        return case_toml(relative_paths(self.document, folder))

    def to_json_dict(self) -> dict:
        """The JSON of ``tune --json``."""
        return {
            "found": self.found,
            "objective": self.objective,
            "best": {p.label: v for p, v in zip(self.free, self.best)},
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "verdict": self.after.verdict,
            "binding": list(self.binding),
            "checks": [c.to_json_dict() for c in self.after.checks],
            "goal": self.goal.to_json_dict(),
            "strict": self.strict,
            "seed": self.seed,
            "budget": self.budget,
            "feasible_evaluations": self.feasible_evaluations,
            "violated": list(self.violated),
            "warnings": [w.to_json_dict() for w in self.after.warnings],
            "free": [{"key": p.label, "low": p.low, "high": p.high, "log": p.log,
                      "start": None if s != s else s, "best": v}
                     for p, s, v in zip(self.free, self.start, self.best)],
            "before": {"verdict": self.before.verdict, "objective": self.objective_before,
                       "checks": [c.to_json_dict() for c in self.before.checks]},
        }
