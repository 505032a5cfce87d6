"""Figure captions of a report section: what is plotted, for which case, and the verdict it
supports. The same text is the figure's alternative text; rendering numbers the figures in
page order (report/sections.py)."""

from __future__ import annotations

# the checks whose verdict each figure supports (those the section has are named)
SUPPORTS = {
    "poles": ("stable",),
    "bode": ("passive",),
    "step": ("response_fidelity", "decay_rate"),
    "z_plane": ("sampled_stable", "decay_rate"),
    "sampled_bode": ("sampled_stable",),
    "discrete_step": ("response_fidelity",),
    "drift": ("robust_drift",),
}


def supported(section, names: tuple) -> str:
    """'stable: pass; passive: FAIL' for those of ``names`` the section checks, else the
    design's verdict."""
    verdicts = {c["name"]: c["passed"] for c in section.checks}
    found = [f"{n}: {'pass' if verdicts[n] else 'FAIL'}" for n in names if n in verdicts]
    design = f"design verdict {section.verdict.upper()}"
    return f"Supports {'; '.join(found)} ({design})." if found else f"Supports the {design}."


def loop_label(section) -> str:
    """How the section's linear results are labelled: the ideal continuous loop where the
    case is sampled ([implementation]), the continuous loop otherwise."""
    return "ideal continuous loop" if section.sampled else "continuous loop"


def section_captions(section) -> dict:
    """Caption text per figure of ``section`` (keys: poles, bode, step, z_plane, sampled_bode,
    discrete_step, contacts, sweep-1, ...)."""
    case, loop = f"“{section.title}”", loop_label(section)
    period = section.sampled["period"] if section.sampled else None
    runs = f"sampled at T = {period} s" if period else "continuous controller"
    texts = {
        "poles": f"Poles of the {loop} linearized at rest (crosses) and of the desired "
                 f"impedance (circles), {case}; an axis spanning decades is symmetric-log.",
        "bode": f"Admittance x/F per axis of the {loop}, achieved (solid) against the desired "
                f"impedance (19) (dotted), {case}.",
        "step": f"Step response of the nonlinear loop ({runs}) under the case's load: pose, "
                f"error against the desired impedance (19) and the base sensor's change from "
                f"its pre-step equilibrium, {case}.",
        "z_plane": f"Eigenvalues z of the loop sampled at T = {period} s with the unit circle "
                   f"and the desired impedance's poles mapped by exp(sT), {case}.",
        "sampled_bode": f"Admittance per axis of the loop sampled at T = {period} s up to "
                        f"Nyquist against the desired impedance, {case}.",
        "discrete_step": f"Step response of the loop sampled at T = {period} s, exact at the "
                         f"samples, against the desired impedance, {case}.",
    }
    if section.robustness and section.robustness.get("figure"):
        texts["drift"] = (f"Unloaded drift of the tip per axis against the size of the model "
                          "error, along the [uncertainty] set's worst corner for the drift "
                          "(0: the nominal plant, 1: that corner): nonlinear equilibria "
                          f"(markers), the first-order line (dashed), max_drift (dotted), {case}.")
    captions = {k: f"{text} {supported(section, SUPPORTS[k])}" for k, text in texts.items()}
    if section.contacts:
        captions["contacts"] = (
            f"Contact map of {case}: the arm at q0 (grey, base marked), every body point "
            "numbered as fts-analyze contacts lists it, coloured and labelled by its verdict, "
            "sized by its environment margin; the worst point ringed. "
            f"{section.contacts['summary']}. " + supported(section, ()))
    for i, spec in enumerate(section.sweeps, start=1):
        captions[f"sweep-{i}"] = (f"{spec['title']} of {case} over {spec['axes']}: the verdict "
                                  "per grid point, the case's own design marked. "
                                  f"Supports the design verdict {section.verdict.upper()}.")
    return captions
