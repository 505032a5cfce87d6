"""The plain-text summary of a sweep, apart from the analyses' (text/summaries.py), so that a
1-DOF map's process prints it without loading the analysis."""

from __future__ import annotations

from fts_analysis.sweep.summary import as_summary
from fts_analysis.text.layout import duration, fit


def sweep_text(result) -> str:
    """How many points are stable and pass, per check, and how fast the sweep ran
    (a SweepSummary, or a SweepResult)."""
    result = as_summary(result)
    points = result.points
    axes = ", ".join(f"{a.label} {a.values[0]:g} to {a.values[-1]:g} ({a.values.size}"
                     f"{', log' if a.log else ''})" for a in result.axes)
    lines = [f"sweep ({result.kind}, variant {result.variant}): {axes}",
             f"points: {points}; stable: {result.stable_points}; all checks pass: "
             f"{result.passing_points}",
             "checks passed at:"]
    lines += [f"  {name}: {passed} of {points}" for name, passed in result.check_counts]
    if getattr(result, "verdict_scope", ""):
        lines.append(f"verdict column: {result.verdict_scope}")
    if result.any_finite_margin:
        low, high = result.margin_range
        lines.append(f"largest real part of the eigenvalues: {low:.6g} to {high:.6g} 1/s")
    design = result.design_margin()
    if design.get("passed") is not None:
        lines.append("the case's own design: " + ("PASS" if design["passed"] else
                     "FAIL (" + ", ".join(design["failed_checks"]) + ")"))
    if None in design["point"].values():
        pass  # the case has no value of its own on an axis: no design point to measure from
    elif design["nearest_failure"] is None:
        lines.append("no grid point fails a check")
    else:
        where = ", ".join(f"{k} = {v:.6g}" for k, v in design["nearest_failure"].items())
        lines.append(f"nearest failing point to the case's own design: {where} (distance "
                     f"{design['distance']:.3g} of the swept range)")
    lines.append(f"computed in {duration(result.compute_seconds)} "
                 f"({points / max(result.compute_seconds, 1e-12):.3g} points/s)")
    return fit(lines)
