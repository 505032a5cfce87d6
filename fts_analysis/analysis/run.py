"""analyze and contact_map of a case: the analysis that fits its kind, on one BLAS thread, with
a numerical breakdown reported as a ConfigurationError (errors.finite_numerics)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fts_analysis.analysis.body_scan import body_margins
from fts_analysis.analysis.cartesian import analyze_cartesian
from fts_analysis.analysis.contacts import ContactMap
from fts_analysis.analysis.contacts import contact_map as build_contact_map
from fts_analysis.analysis.hardware import model_error
from fts_analysis.analysis.one_dof import analyze_one_dof
from fts_analysis.analysis.requirements import requirements_of
from fts_analysis.analysis.result import AnalysisResult
from fts_analysis.analysis.robust import REQUIREMENT_CHECKS, robust_checks
from fts_analysis.analysis.sampled import spectral_radius
from fts_analysis.analysis.verdict import judged, slack
from fts_analysis.case.document import build_case
from fts_analysis.case.limits import POINTS_PER_LINK
from fts_analysis.case.sections import Case, task_axes_of
from fts_analysis.case.uncertainty import document_at
from fts_analysis.errors import CaseError, FtsError, finite_numerics
from fts_analysis.loops.build import closed_loop
from fts_analysis.numerics.threads import single_threaded


@single_threaded
def analyze(case: Case, environment_margin: bool = True,
            contacts: bool | None = None, views: bool = True,
            loaded: bool = False) -> AnalysisResult:
    """Full linear analysis of a case: eigenvalues, equilibrium, stiffness, checks, Bode data,
    and the verdict's warnings (analysis/verdict.py).

    ``environment_margin=False`` skips the environment stiffness margin where no check needs
    it (sweeps). ``contacts``: run the body-contact scan (True), not (False), or as the case
    says (None: with ``requirements.contacts = "required"``, or "warn" unless
    ``environment_margin`` is off). ``views=False`` (sweep points): a Cartesian result without
    its Bode data and perceived stiffness (analysis/cartesian.analyze_cartesian); ``loaded``:
    with the loaded equilibrium and effective stiffness all the same (tune's
    stiffness_error)."""
    if case.kind == "one-dof":
        result = finite_numerics(lambda: analyze_one_dof(case, environment_margin))
    else:
        result = finite_numerics(lambda: analyze_cartesian(case, environment_margin, views,
                                                           loaded))
    if case.document.get("uncertainty"):
        result = with_robust(result, case)
    mode = requirements_of(case.document).contacts
    if contacts is None:
        contacts = mode == "required" or (mode == "warn" and environment_margin)
    if case.kind == "one-dof" or mode == "off" or not contacts:
        return judged(result, case, None, "the body-contact scan was not run")
    if not runs_stable(result):
        return judged(result, case, None, "the loop is not stable")
    required = requirements_of(case.document).min_contact_stiffness
    margins = finite_numerics(lambda: body_margins(case, closed_loop(case), required=required))
    return judged(result, case, margins)


def runs_stable(result: AnalysisResult) -> bool:
    """The loop as it runs is stable: continuous, or sampled with every |z| < 1."""
    if not result.stable:
        return False
    z = result.sampled_eigenvalues
    return z is None or float(np.abs(z).max()) < 1.0


@single_threaded
def contact_map(case: Case, points: int = POINTS_PER_LINK) -> ContactMap:
    """The map of the arm's body (analysis/contacts.py); planar and URDF cases."""
    if case.kind == "one-dof":
        raise CaseError("contacts: a 1-DOF case has one point only (the mass); use analyze")
    loop = closed_loop(case)
    return build_contact_map(case, loop, points, loop_not_stable(loop, case))


def loop_not_stable(loop, case) -> str | None:
    """Why the loop as it runs (at the tip, rigid base) is not stable, or None."""
    a, _ = loop.linearize_at_rest()
    worst = float(np.linalg.eigvals(a).real.max())
    if worst >= 0:
        return f"the loop is not stable (largest real part {worst:.6g} 1/s)"
    if case.implementation is not None:
        radius = spectral_radius(loop, case.implementation)
        if radius >= 1.0:
            return f"the sampled loop is not stable (largest |z| {radius:.6g})"
    return None


RUNS_STABLE = ("sampled_stable", "compliant_stable", "coupled_stable")  # the loop as it runs


def with_robust(result: AnalysisResult, case: Case, executor: str = "local", jobs: int = 1,
                scheduler: str | None = None) -> AnalysisResult:
    """``result`` with the robust checks of the case's [uncertainty] (analysis/robust.py) and
    their JSON ``robust``."""
    m = len(task_axes_of(case.document))
    checks, robust = robust_checks(case, robust_point, m, executor, jobs, scheduler)
    return replace(result, checks=tuple(result.checks) + checks,
                   extra={**(result.extra or {}), "robust": robust})


def robust_point(doc: dict, parameters, deviations, full: bool) -> dict:
    """One point of an [uncertainty] set (case/uncertainty.document_at): its stability, the
    largest real part and the unloaded drift (``plant_stable``), and with ``full`` each
    requirement check's pass and slack from the whole analysis. A point whose equilibrium
    or loop is lost: ``stable`` False, ``max_real_eig`` and ``drift`` None."""
    try:
        case = build_case(document_at(doc, parameters, deviations))
        if not full:
            _, values = model_error(closed_loop(case))
            return {"stable": values["stable"], "max_real_eig": values["max_real_eig"],
                    "drift": values["drift"]}
        result = analyze(case, environment_margin=False, contacts=False, views=False)
    except (FtsError, np.linalg.LinAlgError, FloatingPointError) as err:
        return {"stable": False, "max_real_eig": None, "drift": None, "error": str(err)}
    values = next((c.values for c in result.checks if c.name == "plant_stable"), None)
    if values is None:  # a point without model error (e.g. pd_gain 0): the loop as designed
        _, values = model_error(closed_loop(case))
    requirements = {c.name: {"passed": bool(c.passed), "slack": slack(c), "detail": c.detail}
                    for c in result.checks if c.name in REQUIREMENT_CHECKS}
    failing = [c.name for c in result.checks if c.name in RUNS_STABLE and not c.passed]
    return {"stable": bool(values["stable"]) and not failing,
            "max_real_eig": values["max_real_eig"], "drift": values["drift"],
            "requirements": requirements, "unstable_part": ", ".join(failing) or None,
            "max_abs_z": (result.extra or {}).get("sampled", {}).get("max_abs_eigenvalue")}
