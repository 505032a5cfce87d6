"""The paper reproduction report: the five sections of Section III and Figs. 6-8, computed in
parallel processes, the claims of Sections III and V judged on their measurements, and the
overlays the paper compares by eye ((24) against (28), gains L against H)."""

from __future__ import annotations

import functools

import numpy as np

from fts_analysis.case.document import load_case
from fts_analysis.loops.build import closed_loop
from fts_analysis.report.panels import PAPER_SECTIONS, ReportSection, report_figure
from fts_analysis.report.parts import SectionSpec, compute_sections


def paper_specs() -> list[SectionSpec]:
    """The five sections of the paper report, as cases to compute."""
    origin = "the paper report's section {}"
    return [SectionSpec(load_case(preset, overrides, origin.format(title)), title,
                        f"section-{i + 1}", preset, tuple(overrides), origin.format(title))
            for i, (title, preset, overrides) in enumerate(PAPER_SECTIONS)]


OVERLAYS = (("overlay-24-28", "Figs. 6 and 7: admittance (24) against (28), gains L",
             ((2, "(24), L (Fig. 6)"), (3, "(28), L (Fig. 7)"))),
            ("overlay-L-H", "Figs. 7 and 8: gains L against H, admittance (28)",
             ((3, "(28), L (Fig. 7)"), (4, "(28), H (Fig. 8)"))))
# The pool's tasks (section index, part), longest first as measured (CPU seconds, 2026-12-13,
# after the fused planar loop): the three contact maps 0.6, the planar runs and analyses
# 0.3-0.35, the 1-DOF runs 0.2 and analyses 0.13. The overlays (0.3 each) go next in line as
# soon as their two runs exist.
ORDER = ((4, "contacts"), (3, "contacts"), (2, "contacts"), (4, "run"), (2, "run"),
         (4, "analysis"), (3, "analysis"), (2, "analysis"), (3, "run"), (0, "run"),
         (1, "run"), (0, "analysis"), (1, "analysis"))


def overlay(index: int, runs: dict) -> dict:
    """One overlay figure: ``runs`` maps a label to a SimulationResult."""
    anchor, title, _ = OVERLAYS[index]
    caption = (f"{title}: the nonlinear step responses (continuous controller) of "
               f"{' and '.join(runs)} overlaid per axis, under the same load. Supports the "
               "claims of Section V in the table above.")
    return {"anchor": anchor, "title": title, "caption": caption,
            "figure": report_figure("overlay", runs, "")}


def overlay_of_sections(index: int, runs: dict) -> dict:
    """The overlay ``index`` of the runs of its sections (``runs``: section index -> run)."""
    return overlay(index, {label: runs[i] for i, label in OVERLAYS[index][2]})


def _overlay_runs(index: int, done: dict) -> dict | None:
    """The runs an overlay needs, once every one of its sections is done and has a run."""
    members = OVERLAYS[index][2]
    if any(i not in done or done[i].run is None for i, _ in members):
        return None
    return {label: done[i].run for i, label in members}


def paper_sections(jobs: int = 0, progress=None) -> list[ReportSection]:
    """The paper reproduction: Section III, then Figs. 6-8 (see compute_paper)."""
    return compute_paper(jobs, progress, overlays=False)[0]


def compute_paper(jobs: int = 0, progress=None, overlays: bool = True, meanwhile=None):
    """The five sections and the overlays, their parts over ``jobs`` processes (0: two per
    core; 1: in this process; report_parts.compute_sections). Each overlay starts as soon as
    its two runs exist. ``progress(done, total, title)`` is called as each section is ready;
    ``meanwhile()`` once while the pool computes.

    Returns
    -------
    (list of ReportSection in paper order, list of overlay dicts)
    """
    followups = tuple((tuple(i for i, _ in members), functools.partial(overlay_of_sections, k), k)
                      for k, (_, _, members) in enumerate(OVERLAYS)) if overlays else ()
    sections, figures = compute_sections(paper_specs(), jobs, list(ORDER), progress, followups,
                                         meanwhile)
    return sections, [figures[k] for k in sorted(figures)]


def _rest_eigenvalues(preset: str, overrides: list[str]):
    """Eigenvalues of a loop linearized at rest (a design the paper says must fail)."""

    jacobian, _ = closed_loop(load_case(preset, overrides)).linearize_at_rest()
    return np.linalg.eigvals(jacobian)


def _claim(text: str, where: str, expected: str, measured: str, passed: bool) -> dict:
    return {"claim": text, "where": where, "expected": expected, "measured": measured,
            "passed": bool(passed)}


def section_three_claims(basic: dict, compensated: dict) -> list[dict]:
    """Claims of Section III, judged on the two 1-DOF sections' measurements."""
    case = load_case("one-dof")
    k_d, p, m, m_d = case.impedance.stiffness, case.controller.p, case.mass, \
        case.impedance.inertia
    series = k_d * p / (k_d + p)
    k13, k18 = basic["effective_stiffness"], compensated["effective_stiffness"]
    light = _rest_eigenvalues("one-dof", ["impedance.inertia=0.5"]).real.max()
    stiff = _rest_eigenvalues("one-dof", ["admittance.variant=compensated",
                                          f"impedance.stiffness={1.2 * p}"]).real.max()
    proofs = all(basic["checks"].get(n) and compensated["checks"].get(n)
                 for n in ("lyapunov_derivative", "lyapunov_positive_definite"))
    passive = all(s["checks"].get(n) for s in (basic, compensated)
                  for n in ("storage_derivative", "passive"))
    return [
        _claim("With admittance (13) the loop reaches the series stiffness K_d P/(K_d + P), "
               "not K_d", "(13), (17)", f"{series:.6g} N/m",
               f"{k13:.6g} N/m (DC gain of the linearized loop; relative gap "
               f"{abs(k13 - series) / series:.1e})", abs(k13 - series) <= 1e-6 * series),
        _claim("With admittance (18) the loop reaches K_d exactly", "(18)", f"{k_d:.6g} N/m",
               f"{k18:.6g} N/m (relative gap {abs(k18 - k_d) / k_d:.1e})",
               abs(k18 - k_d) <= 1e-6 * k_d),
        _claim(f"For M_d > M ({m_d:g} kg > {m:g} kg) the loop is asymptotically stable: "
               "V̇ = −D_d ẋ_d² − D (ẋ − ẋ_d)²", "(14)-(15), Lyapunov V",
               "largest Re λ < 0 1/s; V̇ as stated",
               f"largest Re λ {basic['max_real_eig']:.4g} 1/s with (13), "
               f"{compensated['max_real_eig']:.4g} 1/s with (18); V̇ re-derived by sympy: "
               f"{'equal' if proofs else 'differs'}",
               proofs and basic["max_real_eig"] < 0 and compensated["max_real_eig"] < 0),
        _claim("The target inertia must exceed M, otherwise (12) is unstable", "(12)",
               "largest Re λ > 0 1/s at M_d = 0.5 kg < M = 1 kg",
               f"largest Re λ {light:.4g} 1/s at M_d = 0.5 kg", light > 0),
        _claim("The loop is passive from F_ext to ẋ", "Section III, storage S",
               "Ṡ = −D_d ẋ_d² − D (ẋ − ẋ_d)² + ẋ F_ext; Re G(jω) ≥ 0",
               "storage derivatives re-derived by sympy: "
               + ("equal" if passive else "differ") + f"; (13): {basic['details']['passive']}",
               passive),
        _claim("(18) needs K_d < P", "(18)", "unstable at K_d = 1.2 P",
               f"largest Re λ {stiff:.4g} 1/s at K_d = {1.2 * p:g} N/m", stiff > 0),
    ]


def _mm(value: float) -> str:
    return f"{value * 1e3:.4g} mm"


def _um(value: float) -> str:
    return f"{value * 1e6:.3g} µm"


def section_five_claims(fig6: dict, fig7: dict, fig8: dict) -> list[dict]:
    """Claims of Section V, judged on the simulations and equilibria of Figs. 6-8."""
    desired = fig6["desired_static"][0]
    error24 = fig6["equilibrium"]["x"][0] - desired
    error28 = fig7["equilibrium"]["x"][0] - desired
    k28 = np.diag(np.atleast_2d(fig7["effective_stiffness"]))
    k_d = np.diag(np.atleast_2d(fig7["desired_stiffness"]))
    k_gap = float(np.max(np.abs(k28 - k_d) / k_d))
    ratios = [fig8["peak_error"][i] / fig7["peak_error"][i] for i in (1, 2)]
    drift = fig6["final_offset"]
    transient = fig7["peak_error"][0] / abs(desired)
    return [
        _claim("Admittance (24) with gains L leaves a steady-state error in x (finite P)",
               "Fig. 6", "x̂ - x_des > 0 (the paper reads about 0.24 %)",
               f"x̂ - x_des = {_um(error24)} = {100 * error24 / desired:.3g} % of "
               f"{_mm(desired)} (equilibrium; simulation at 3 s: "
               f"{_um(fig6['final_error'][0])})", error24 > 1e-3 * desired),
        _claim("With (24) the arm also moves in y and φ, which should stay at rest",
               "Fig. 6", "y, φ ≠ 0",
               f"at 3 s: y - y0 = {_um(drift[1])}, φ - φ0 = {drift[2] * 1e6:.3g} µrad",
               abs(drift[1]) > 1e-7 and abs(drift[2]) > 1e-7),
        _claim("Admittance (28) removes the steady-state error in x", "Fig. 7",
               "|x̂ - x_des| < 1 % of (24)'s",
               f"x̂ - x_des = {_um(error28)} ({abs(error28 / error24):.2g} of (24)'s); "
               f"remaining at the equilibrium: y {_um(fig7['equilibrium']['x'][1])}, φ "
               f"{fig7['equilibrium']['x'][2] * 1e6:.3g} µrad (J_b and g_b are evaluated at "
               "q_d, not at q̂)",
               abs(error28) < 0.01 * abs(error24)),
        _claim("(28) brings the effective stiffness to K_d (first-order q̂ of (27))",
               "(27)-(28), Fig. 7", "relative gap < 1 %",
               f"diag K_eff = {', '.join(f'{k:.6g}' for k in k28)}; largest gap "
               f"{100 * k_gap:.3g} %", k_gap < 0.01),
        _claim("With (28) the transient in x is close to the desired one", "Fig. 7",
               "max |x - x_des| < 5 % of x_des(∞)",
               f"{_um(fig7['peak_error'][0])} = {100 * transient:.3g} %", transient < 0.05),
        _claim("The higher gains H shrink the y and φ transients", "Fig. 8 against Fig. 7",
               "max |y - y_des| and max |φ - φ_des| below half of gains L's",
               f"y: {_um(fig7['peak_error'][1])} → {_um(fig8['peak_error'][1])} "
               f"(× {ratios[0]:.2g}); "
               f"φ: {fig7['peak_error'][2] * 1e6:.3g} → {fig8['peak_error'][2] * 1e6:.3g} µrad "
               f"(× {ratios[1]:.2g})", max(ratios) < 0.5),
    ]


def paper_claims(sections: list[ReportSection], figures: list[dict] | None = None) -> dict:
    """The claims table of the paper report, with its overlays (drawn here when not given)."""
    measured = [s.measured for s in sections]
    rows = section_three_claims(measured[0], measured[1]) + \
        section_five_claims(measured[2], measured[3], measured[4])
    if figures is None:
        done = dict(enumerate(sections))
        figures = [overlay(k, runs) for k in range(len(OVERLAYS))
                   if (runs := _overlay_runs(k, done)) is not None]
    return {"rows": rows, "passed": sum(r["passed"] for r in rows), "overlays": figures}
