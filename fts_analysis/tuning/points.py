"""One design of a tune through ``analyze``, as ``check`` judges it.

Without ``strict`` a point runs the analysis a sweep point runs (no Bode data, no body-contact
scan unless ``requirements.contacts = "required"``, no environment margin unless a check needs
it): the same checks and so the same pass/fail, only the warnings that ``--strict`` alone turns
into failures are left out. With ``strict`` a point runs the whole analysis of ``check``.
The tuned design is analysed in full at the end either way (tuning/search.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import build_case
from fts_analysis.case.overrides import document_at
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import FtsError
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.tuning.objective import Goal, Point, failed_point, point_of


@dataclass(frozen=True)
class Evaluator:
    """What every worker needs to judge a point: the case document (``--set`` applied), the
    free parameters, the goal and ``strict``."""

    doc: dict
    free: tuple
    goal: Goal
    strict: bool

    def values(self, unit) -> tuple:
        """The free parameters' values at a point of the unit box."""
        return tuple(p.value(u) for p, u in zip(self.free, unit))

    def document(self, values) -> dict:
        return document_at(self.doc, self.free, values)


def analysis_of(doc: dict, goal: Goal, strict: bool, full: bool = False):
    """``analyze`` of a case document: in full (as ``check``) with ``full`` or ``strict``,
    else as a sweep point, with the loaded equilibrium where the goal reads the effective
    stiffness."""
    case = build_case(validate_document(doc))
    if full or strict:
        return analyze(case)
    return analyze(case, environment_margin=False, views=False,
                   loaded=goal.name == "stiffness_error")


@single_threaded
def evaluate(evaluator: Evaluator, unit: tuple) -> Point:
    """The Point at ``unit`` (a point of the unit box); runs in a worker, so top level."""
    values = evaluator.values(unit)
    try:
        result = analysis_of(evaluator.document(values), evaluator.goal, evaluator.strict)
    except (FtsError, np.linalg.LinAlgError):  # no equilibrium, singular pose, ...
        return failed_point(values)
    return point_of(values, result, evaluator.goal, evaluator.strict)
