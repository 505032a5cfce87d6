"""Entry points that dispatch on the case kind; the CLI and users' scripts call these."""

from __future__ import annotations

from fts_analysis.analysis.result import AnalysisResult
from fts_analysis.case import Case


def analyze(case: Case) -> AnalysisResult:
    """Full linear analysis of a case: eigenvalues, equilibrium, stiffness, checks, Bode data."""
    if case.kind == "planar":
        from fts_analysis.analysis.cartesian import analyze_cartesian

        return analyze_cartesian(case)
    from fts_analysis.analysis.one_dof import analyze_one_dof

    return analyze_one_dof(case)
