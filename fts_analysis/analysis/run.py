"""analyze and contact_map of a case: the analysis that fits its kind, on one BLAS thread, with
a numerical breakdown reported as a ConfigurationError (errors.finite_numerics)."""

from __future__ import annotations

from fts_analysis.analysis.cartesian import analyze_cartesian
from fts_analysis.analysis.contacts import ContactMap
from fts_analysis.analysis.contacts import contact_map as build_contact_map
from fts_analysis.analysis.one_dof import analyze_one_dof
from fts_analysis.analysis.result import AnalysisResult
from fts_analysis.case.sections import Case
from fts_analysis.errors import CaseError, finite_numerics
from fts_analysis.loops.build import closed_loop
from fts_analysis.numerics.threads import single_threaded


@single_threaded
def analyze(case: Case, environment_margin: bool = True) -> AnalysisResult:
    """Full linear analysis of a case: eigenvalues, equilibrium, stiffness, checks, Bode data.

    ``environment_margin=False`` skips the environment stiffness margin where no check needs
    it (sweeps)."""
    run = analyze_one_dof if case.kind == "one-dof" else analyze_cartesian
    return finite_numerics(lambda: run(case, environment_margin))


@single_threaded
def contact_map(case: Case, points: int = 5) -> ContactMap:
    """The map of the arm's body (analysis/contacts.py); planar and URDF cases."""
    if case.kind == "one-dof":
        raise CaseError("contacts: a 1-DOF case has one point only (the mass); use analyze")
    return build_contact_map(case, closed_loop(case), points)
