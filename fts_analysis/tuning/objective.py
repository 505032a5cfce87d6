"""What tune optimises at a design: the verdict of ``check`` (feasible: it passes; with
``strict``: it does not even warn), the objective, and for an infeasible design a continuous
measure of how far it is from passing.

- The default objective (``Goal()``) maximises the smallest normalised slack over the checks
  (analysis/verdict.slack: 0 at a check's limit), the design furthest inside the verdict.
- ``Goal("minimize", NAME)`` / ``Goal("maximize", NAME)`` take a check's own value
  (``check_value``), whether or not ``[requirements]`` gates it: ``stiffness_error`` and
  ``drift`` are computed from the analysis where the case sets no limit for them.
- The search minimises ``score``: the objective (negated when maximised) for a feasible
  design, ``INFEASIBLE + violation`` for one that is not, so every feasible design ranks
  above every infeasible one, and infeasible ones rank by their violation: the sum over the
  failing checks (and with ``strict`` the warnings) of how far each is beyond its limit,
  ``x / (1 + x)`` of it (0 at the limit, below 1), 1 for a check without a measure. The
  violation only leads the search; feasibility is the verdict's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.requirements import drift_check, stiffness_error_check
from fts_analysis.analysis.verdict import slack

INFEASIBLE = 1e9  # the score of an infeasible design, plus its violation
FEASIBLE_CAP = 1e8  # feasible scores are clipped to +-this, below every infeasible one
SENSE = ("minimize", "maximize")
# a check's own value: the first of these keys its values hold (e.g. stiffness_error: error)
VALUE_KEYS = ("error", "drift", "ratio", "margin", "max_real_eig", "max_abs_eigenvalue",
              "min_eig", "min_hermitian_eig", "scale", "cond_j", "p_min_eig", "p")
COMPUTED = ("stiffness_error", "drift")  # valued even where [requirements] does not gate them


@dataclass(frozen=True)
class Goal:
    """``sense`` "maximize" of the smallest slack (``name`` None), or "minimize" /
    "maximize" of the check ``name``'s value."""

    sense: str = "maximize"
    name: str | None = None

    @property
    def label(self) -> str:
        return "smallest slack" if self.name is None else self.name

    @property
    def text(self) -> str:
        """The goal in words: "maximize the smallest slack", "minimize stiffness_error"."""
        return ("maximize the smallest slack" if self.name is None
                else f"{self.sense} {self.name}")

    def to_json_dict(self) -> dict:
        return {"sense": self.sense, "name": self.name, "label": self.label}


def check_value(check) -> float | None:
    """The number a check is judged by (its first VALUE_KEYS entry), None where it has none
    (a loop without an effective stiffness, ...)."""
    values = check.values or {}
    for key in VALUE_KEYS:
        value = values.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value) if math.isfinite(value) else None
        if key in values:
            return None
    return None


def named_check(result, name: str):
    """The check ``name`` of an analysis, computed without a limit where [requirements]
    does not gate it (stiffness_error, drift), or None where the analysis has no such
    check."""
    for check in result.checks:
        if check.name == name:
            return check
    if name == "stiffness_error":
        return stiffness_error_check(result.effective_stiffness, result.desired_stiffness,
                                     math.inf)
    if name == "drift" and (result.extra or {}).get("model_error") is not None:
        return drift_check(result.extra["model_error"], math.inf)
    return None


def objective_of(result, goal: Goal) -> float | None:
    """The objective's value at an analysis (None where it has none)."""
    if goal.name is None:
        rooms = [r for r in (slack(c) for c in result.checks) if r is not None]
        return min(rooms) if rooms else None
    check = named_check(result, goal.name)
    return None if check is None else check_value(check)


def feasible(result, strict: bool) -> bool:
    """``check`` passes the design: verdict pass or warn, with ``strict`` pass only."""
    return result.verdict == "pass" or (result.verdict == "warn" and not strict)


def violation(result, strict: bool) -> tuple[float, tuple[str, ...]]:
    """(the violation, the names of what is violated) of an analysis (see the module)."""
    failing = [c for c in result.checks if not c.passed]
    failing_names, total = [], 0.0
    for check in failing:
        failing_names.append(check.name)
        total += _squashed(_shortfall(check))
    if strict:
        for warning in result.warnings:
            failing_names.append(warning.name)
            total += _squashed(_warning_shortfall(warning))
    return total, tuple(failing_names)


def _squashed(amount: float | None) -> float:
    if amount is None or not math.isfinite(amount):
        return 1.0
    amount = max(amount, 0.0)
    return amount / (1.0 + amount)


def _shortfall(check) -> float | None:
    """How far a failing check is beyond its limit: -slack where it has one, else the
    amount its stability or definiteness number is on the wrong side (None: no measure)."""
    room = slack(check)
    if room is not None:
        return -room
    values = check.values or {}
    for key, sign, offset in (("max_real_eig", 1.0, 0.0), ("max_abs_eigenvalue", 1.0, -1.0),
                              ("margin", -1.0, 0.0), ("min_eig", -1.0, 0.0),
                              ("velocity_form_min_eig", -1.0, 0.0),
                              ("position_form_min_eig", -1.0, 0.0),
                              ("min_hermitian_eig", -1.0, 0.0), ("p_min_eig", -1.0, 0.0)):
        value = values.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and (
                sign * (value + offset) > 0):
            return sign * (value + offset)
    return None


def _warning_shortfall(warning) -> float | None:
    """How far a warning is from going away: a thin margin's slack below requirements.
    thin_margin, a body point's margin below the required stiffness (relative), a joint's
    share of its range below the margin (relative); None (1) for the others."""
    values = warning.values or {}
    if warning.name.startswith("thin_") and values.get("slack") is not None:
        return values["thin_margin"] - values["slack"]
    if warning.name == "body_contacts" and values.get("margin") is not None:
        return 1.0 - values["margin"] / values["required"]
    if warning.name == "joint_limits" and values.get("margin_share"):
        return 1.0 - values["share"] / values["margin_share"]
    return None


@dataclass(frozen=True)
class Point:
    """One evaluated design: the free parameters' ``values``, whether it is ``feasible``, its
    ``objective`` (None where it has none) and the ``score`` the search minimises."""

    values: tuple
    feasible: bool
    objective: float | None
    score: float


def score_of(feasible_: bool, objective: float | None, violation_: float, goal: Goal) -> float:
    """What the search minimises (see the module)."""
    if not feasible_:
        return INFEASIBLE + violation_
    if objective is None:
        return FEASIBLE_CAP
    signed = -objective if goal.sense == "maximize" else objective
    return float(np.clip(signed, -FEASIBLE_CAP, FEASIBLE_CAP))


def point_of(values: tuple, result, goal: Goal, strict: bool) -> Point:
    """The Point of an analysis at ``values``."""
    ok = feasible(result, strict)
    objective = objective_of(result, goal)
    amount = 0.0 if ok else violation(result, strict)[0]
    return Point(values, ok, objective, score_of(ok, objective, amount, goal))


def failed_point(values: tuple) -> Point:
    """A design that could not be analysed (no equilibrium, a singular configuration):
    infeasible, with a violation above any analysed design's measured ones."""
    return Point(values, False, None, INFEASIBLE + 100.0)
