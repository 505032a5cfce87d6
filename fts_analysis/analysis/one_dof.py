"""Analysis of the 1-DOF loop (14)-(15) and its compensated twin with (18)."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.checks import Check, passivity_check, stability_check
from fts_analysis.analysis.hardware import hardware_checks
from fts_analysis.analysis.linear import frequency_grid, frequency_response, is_hurwitz
from fts_analysis.analysis.requirements import (
    not_meaningful_reason,
    requirement_checks,
    requirements_json,
    sampled_views,
)
from fts_analysis.analysis.response import loop_models
from fts_analysis.analysis.result import AnalysisResult, FrequencyResponse
from fts_analysis.case.sections import OneDofCase
from fts_analysis.formulas import unicode_formula
from fts_analysis.generated.section3_forms import FUNCTIONS, PROOFS
from fts_analysis.loops.one_dof import (
    OUTPUT_NAMES,
    STATE_NAMES,
    is_defined,
    one_dof_loop,
    state_space_matrices,
)


def state_space(case: OneDofCase):
    """The python-control model: states (x, x_d, x', x_d'), input F_ext, outputs x and x'."""
    import control  # python-control (0.3 s): only state_space callers need it

    return control.ss(*state_space_matrices(case), states=list(STATE_NAMES), inputs=["F_ext"],
                      outputs=list(OUTPUT_NAMES))


def analyze_one_dof(case: OneDofCase, environment_margin: bool = True) -> AnalysisResult:
    """Eigenvalues, equilibrium, achieved stiffness, checks and Bode data of a 1-DOF case."""
    imp = case.impedance
    checks = [positive_gains(case), inertia_condition(case)]
    if case.variant == "compensated":
        checks.append(stiffness_bound(case))
    if not is_defined(case):
        reason = undefined_reason(case)
        checks.append(Check("stable", False, reason))
        return AnalysisResult("one-dof", case.name, case.variant, False, np.zeros(0, complex),
                              {"x": None, "x_d": None, "reason": reason}, None, imp.stiffness,
                              tuple(checks), None, not_meaningful=reason)
    matrices = a, b, c, _ = state_space_matrices(case)  # python-control not needed here
    eigenvalues = np.linalg.eigvals(a)
    stable = is_hurwitz(eigenvalues)
    checks.append(stability_check(eigenvalues, stable))
    checks.extend(proof_checks(case))
    checks.append(passivity_check(a, b, c[1:], eigenvalues))

    loop = one_dof_loop(case)
    checks, extra = hardware_checks(loop, case, tuple(checks), environment_margin)
    ideal, running = loop_models(loop, case, *loop.linearize_at_rest())
    reason = not_meaningful_reason(running)
    equilibrium, effective = {"x": None, "x_d": None, "reason": reason}, None
    if reason is None:
        static = -np.linalg.solve(a, b[:, 0])  # d(state)/dF_ext at DC
        offsets = static * case.load.force
        equilibrium = {"x": float(offsets[0]), "x_d": float(offsets[1])}
        effective = 1.0 / float(c[0] @ static)
    required, response = requirement_checks(running, case, effective, extra)
    extra["requirements"] = requirements_json(case)
    z_values, sampled_response = sampled_views(running, extra)
    return AnalysisResult(
        kind="one-dof",
        name=case.name,
        variant=case.variant,
        stable=stable,
        eigenvalues=eigenvalues,
        equilibrium=equilibrium,
        effective_stiffness=effective,
        desired_stiffness=imp.stiffness,
        checks=checks + required,
        frequency_response=admittance_response(matrices, eigenvalues, case, ideal.label),
        extra=extra,
        not_meaningful=reason,
        sampled_eigenvalues=z_values,
        sampled_frequency_response=sampled_response,
        step_response=response,
    )


def admittance_response(matrices, eigenvalues: np.ndarray, case: OneDofCase,
                        label: str = "loop") -> FrequencyResponse:
    """Achieved x/F_ext of the loop next to the desired 1/(M_d s^2 + D_d s + K_d); no
    achieved response where the loop is not stable. ``matrices``: (A, B, C, D)."""
    a, b, c, d = matrices
    omega = frequency_grid(eigenvalues)
    achieved = frequency_response(a, b, c[:1], d[:1], omega)[:, :, 0]
    s = 1j * omega
    imp = case.impedance
    desired = 1.0 / (imp.inertia * s**2 + imp.damping * s + imp.stiffness)
    if not is_hurwitz(eigenvalues):
        return FrequencyResponse(omega, None, desired[:, None], ("x",),
                                 f"the {label} is not stable: its frequency response is not "
                                 "meaningful")
    return FrequencyResponse(omega, achieved, desired[:, None], ("x",))


def undefined_reason(case: OneDofCase) -> str:
    if case.impedance.inertia == case.mass:
        return ("M_d = M: the admittance inertia M_d - M vanishes, (13) loses its inertia and "
                "the loop (14)-(15) is not defined")
    return "K_d = P: the compensated stiffness K_d P/(P - K_d) of (18) is infinite"


def positive_gains(case: OneDofCase) -> Check:
    p, d = case.controller.p, case.controller.d
    return Check("positive_gains", p > 0 and d > 0, f"P = {p:g} N/m, D = {d:g} N s/m",
                 {"p": p, "d": d})


def inertia_condition(case: OneDofCase) -> Check:
    """M_d > M, from (12): the admittance inertia M_d - M must be positive."""
    m_d, m = case.impedance.inertia, case.mass
    ok = m_d > m
    relation = ">" if ok else "<="
    hint = "" if ok else f"; impedance.inertia must be above M = {m:g} kg"
    return Check("inertia_condition", ok,
                 f"M_d = {m_d:g} kg {relation} M = {m:g} kg (margin {m_d - m:g} kg){hint}",
                 {"M_d": m_d, "M": m, "margin": m_d - m})


def stiffness_bound(case: OneDofCase) -> Check:
    """K_d < P, required by (18)."""
    k, p = case.impedance.stiffness, case.controller.p
    ok = k < p
    relation = "<" if ok else ">="
    return Check("stiffness_bound", ok,
                 f"K_d = {k:g} N/m {relation} P = {p:g} N/m (margin {p - k:g} N/m)",
                 {"K_d": k, "P": p, "margin": p - k})


def proof_checks(case: OneDofCase) -> list[Check]:
    """Symbolic V' identities of Section III, and definiteness of V and S at the case's numbers.

    The identities and the forms come from symbolic/section3.py through its generated closed
    forms (generated/section3_forms.py), so no sympy runs here.
    """
    values = (case.mass, case.impedance.inertia, case.impedance.damping,
              case.impedance.stiffness, case.controller.p, case.controller.d)
    checks = []
    for name, label in (("lyapunov", "Lyapunov function V"), ("storage", "storage function S")):
        holds, derivative, expected = PROOFS[(case.variant, name)]
        checks.append(Check(f"{name}_derivative", holds,
                            f"{label}: derived d/dt = {unicode_formula(derivative)}; "
                            f"{'equals' if holds else 'differs from'} "
                            f"{unicode_formula(expected)}"))
        mins = []
        for form in ("mass_form", "stiffness_form"):
            a, b, c = (float(v) for v in FUNCTIONS[case.variant][f"{name}_{form}"](*values))
            mins.append(float(np.linalg.eigvalsh(np.array([[a, b], [b, c]]))[0]))
        ok = min(mins) > 0
        what = "positive_definite" if name == "lyapunov" else "bounded_below"
        checks.append(Check(f"{name}_{what}", ok,
                            f"{label}: smallest eigenvalue of the velocity form {mins[0]:.6g}, "
                            f"of the position form {mins[1]:.6g}",
                            {"velocity_form_min_eig": mins[0], "position_form_min_eig": mins[1]}))
    return checks
