"""The report's first screen: one summary row per design and the table of contents."""

from __future__ import annotations

import numpy as np

UPPER_LIMITS = ("error", "drift")  # a check's values: measured <= limit
LOWER_LIMITS = ("ratio", "margin")  # measured >= limit


def closest_requirement(checks) -> dict | None:
    """The requirement check nearest its limit: the largest measured/limit (upper limits) or
    limit/measured (lower limits) among checks whose values carry a limit; None if none do."""
    best = None
    for check in checks:
        values, limit = check.values or {}, (check.values or {}).get("limit")
        for key in UPPER_LIMITS + LOWER_LIMITS:
            value = values.get(key)
            if not isinstance(value, (int, float)) or not isinstance(limit, (int, float)):
                continue
            if key in UPPER_LIMITS:
                use = value / limit if limit else float("inf")
            else:
                use = limit / value if value > 0 else float("inf")
            if best is None or use > best["use"] or not check.passed:
                best = {"name": check.name, "use": use, "passed": check.passed,
                        "text": f"{key} {value:.3g} (limit {'<=' if key in UPPER_LIMITS else '>='}"
                                f" {limit:g})"}
            break
        if best is not None and not best["passed"]:
            break
    return best


def summary_row(section, analysis, desired_decay: float | None = None) -> dict:
    """One line of the first screen's table: verdict, closest requirement, worst pole, stiffness
    error (plain strings)."""
    closest = closest_requirement(analysis.checks)
    sampled = (analysis.extra or {}).get("sampled")
    if closest is not None:
        margin = f"{closest['name']}: {closest['text']}"
    elif sampled is not None and sampled.get("largest_delay") is not None:
        margin = (f"delay margin: stable up to {sampled['largest_delay']} samples "
                  f"(runs with {sampled['delay']})")
    elif section.failures:
        margin = f"{section.failures[0]['name']} fails"
    elif analysis.eigenvalues.size and desired_decay:
        decay = -float(np.max(analysis.eigenvalues.real))
        margin = (f"slowest decay {decay:.4g} 1/s (desired impedance: {desired_decay:.4g} 1/s); "
                  "no [requirements]")
    else:
        margin = "no requirement limits this design"
    if sampled is not None:
        pole = f"|z| = {sampled['max_abs_eigenvalue']:.6g} (sampled)"
    elif analysis.eigenvalues.size:
        pole = f"max Re λ = {np.max(analysis.eigenvalues.real):.4g} 1/s"
    else:
        pole = "not defined"
    return {"anchor": section.anchor, "title": section.title, "passed": section.passed,
            "verdict": section.verdict,
            "margin": margin, "pole": pole, "stiffness": stiffness_error(analysis)}


def stiffness_error(analysis) -> str:
    """Largest relative error of the effective stiffness's diagonal against K_d's, in %."""
    if analysis.effective_stiffness is None or not analysis.stable:
        return "not meaningful (loop not stable)"
    k_eff = np.diag(np.atleast_2d(analysis.effective_stiffness))
    k_d = np.diag(np.atleast_2d(analysis.desired_stiffness))
    worst = float(np.max(np.abs(k_eff - k_d) / np.abs(k_d)))
    return f"{100 * worst:.3g} %" if worst >= 1e-9 else "< 1e-7 %"


def table_of_contents(sections: list, claims: dict | None) -> list[dict]:
    """Anchors and titles of the report's parts, in page order."""
    items = [{"anchor": "summary", "title": "Summary of the designs"}]
    if claims:
        items.append({"anchor": "claims", "title": "The paper's claims against measurements"})
    items += [{"anchor": s.anchor, "title": s.title} for s in sections]
    items.append({"anchor": "provenance", "title": "Provenance: what produced this report"})
    return items
