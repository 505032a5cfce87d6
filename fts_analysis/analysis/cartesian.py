"""Analysis of the Cartesian loop (24)/(28), planar or URDF arm: the paper gives none; we linearize.

Linearization at the unloaded equilibrium (closed form, see CartesianLoop.linearize_at_rest),
equilibrium of the full nonlinear loop under the case's load, the achieved stiffness from the
equilibrium's sensitivity to the load, checks, and per-axis frequency responses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.checks import (
    Check,
    lyapunov_equation,
    min_symmetric_eig,
    stability_check,
)
from fts_analysis.analysis.hardware import hardware_checks
from fts_analysis.analysis.joint_limits import limit_distances, margin_of
from fts_analysis.analysis.linear import frequency_grid, frequency_response, is_hurwitz
from fts_analysis.analysis.nullspace import nullspace_check
from fts_analysis.analysis.ports import contact_label, perceived_stiffness, port_passivity_check
from fts_analysis.analysis.requirements import (
    not_meaningful_reason,
    requirement_checks,
    requirements_json,
    sampled_views,
)
from fts_analysis.analysis.response import loop_models
from fts_analysis.analysis.result import AnalysisResult, FrequencyResponse
from fts_analysis.case.sections import PlanarCase, UrdfCase
from fts_analysis.errors import CaseError, ConfigurationError, shown
from fts_analysis.loops.build import CONDITION_LIMIT, cartesian_loop
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.environment import port_rows


def output_rows(loop: CartesianLoop) -> tuple[np.ndarray, np.ndarray]:
    """C_x (m, N) and C_v (m, N): dx = J dq and dx' = J dq' at q0."""
    n, m = loop.n, loop.m
    jac = loop.model.kinematics(loop.q0).jacobian
    c_x, c_v = np.zeros((m, 2 * n + 2 * m)), np.zeros((m, 2 * n + 2 * m))
    c_x[:, :n] = jac
    c_v[:, n:2 * n] = jac
    return c_x, c_v


@dataclass(frozen=True)
class LinearVerdict:
    """The checks of a Cartesian loop at rest, with the linearization they came from.

    ``a``, ``b`` are None where the loop is not built (compensated with J^T K_d J < P).
    """

    checks: tuple
    a: np.ndarray | None
    b: np.ndarray | None
    eigenvalues: np.ndarray
    stable: bool


def linear_verdict(loop: CartesianLoop, variant: str, refine: bool = True) -> LinearVerdict:
    """Every check of ``analyze`` that needs only the linearization at rest (sweeps use this).

    ``refine=False`` skips locating the worst passivity frequency precisely (same verdict).
    """
    checks = [positive_gains(loop), inertia_condition(loop)]
    if variant == "compensated":
        checks.append(stiffness_bound(loop))
    checks.append(jacobian_condition(loop))
    if variant == "compensated" and not checks[2].passed:
        checks.append(Check("stable", False, "(28) needs J^T K_d J < P: the loop is not built"))
        return LinearVerdict(tuple(checks), None, None, np.zeros(0, complex), False)
    a, b = loop.linearize_at_rest()
    eigenvalues = np.linalg.eigvals(a)
    stable = is_hurwitz(eigenvalues)
    checks.append(stability_check(eigenvalues, stable))
    if loop.redundant:
        checks.append(nullspace_check(loop, a))
    checks.append(lyapunov_equation(a, stable))
    checks.append(port_passivity_check(a, b, port_rows(loop)[1], eigenvalues, loop.contact,
                                       refine))
    return LinearVerdict(tuple(checks), a, b, eigenvalues, stable)


def stiffness_at_rest(loop: CartesianLoop, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(dx/dF)^-1 at the unloaded equilibrium: the inverse DC gain of the linearization."""
    return np.linalg.inv(output_rows(loop)[0] @ -np.linalg.solve(a, b))


def _loaded_equilibrium(loop: CartesianLoop, force: np.ndarray) -> np.ndarray:
    """The equilibrium under the case's load; a load that pushes the set-point out of the
    workspace (or lets Newton's method diverge) is a CaseError naming load.force."""
    try:
        return loop.equilibrium(force)
    except (ConfigurationError, np.linalg.LinAlgError) as err:
        raise CaseError(f"case key 'load.force' = {shown(np.asarray(force).tolist())}: no "
                        f"static equilibrium under this load ({err}); expected a load the "
                        "arm can hold inside its workspace with the case's gravity and gains",
                        key="load.force") from None


@dataclass(frozen=True)
class LoopVerdict:
    """What analyze_cartesian knows before the requirements, the sampled views and the Bode
    data: all a sweep row reads (sweep._analysis_row). ``checks`` are the loop's and the
    hardware's; ``running`` (LinearModel of the loop as it runs), ``reason`` (why the
    equilibrium means nothing, or None), ``equilibrium`` and ``effective`` (the effective
    stiffness, None unless meaningful) are None where the loop is not built (verdict.a None)."""

    loop: CartesianLoop
    verdict: LinearVerdict
    checks: tuple
    extra: dict
    ideal: object = None
    running: object = None
    reason: str | None = None
    equilibrium: dict | None = None
    effective: list | None = None


def loop_verdict(case: PlanarCase | UrdfCase, environment_margin: bool = True,
                 linear: LinearVerdict | None = None, loaded: bool = True) -> LoopVerdict:
    """The linear verdict, the hardware checks and the loaded equilibrium of a case;
    ``linear``: the linear verdict of the same continuous loop, where it is known;
    ``loaded=False``: no loaded equilibrium (nor effective stiffness)."""
    loop = cartesian_loop(case)
    verdict = linear_verdict(loop, case.variant) if linear is None else linear
    if verdict.a is None:
        return LoopVerdict(loop, verdict, verdict.checks, {})
    checks, extra = hardware_checks(loop, case, verdict.checks, environment_margin)
    ideal, running = loop_models(loop, case, verdict.a, verdict.b)
    reason = not_meaningful_reason(running)
    equilibrium = {"q": None, "x": None, "x_d": None, "reason": reason}
    effective = None
    if reason is None and loaded:
        z_eq = _loaded_equilibrium(loop, case.load.force)  # continuation; CaseError if none
        q_eq, _, xd_eq, _ = loop.split(z_eq)
        equilibrium = {"q": q_eq.tolist(), "x": (loop.pose(z_eq) - loop.x0).tolist(),
                       "x_d": (xd_eq - loop.x0).tolist()}
        effective = effective_stiffness(loop, z_eq, case.load.force).tolist()
    return LoopVerdict(loop, verdict, checks, extra, ideal, running, reason, equilibrium,
                       effective)


def analyze_cartesian(case: PlanarCase | UrdfCase, environment_margin: bool = True,
                      views: bool = True, loaded: bool = False) -> AnalysisResult:
    """Eigenvalues, equilibrium, effective stiffness, checks and Bode data of a Cartesian case;
    ``views=False`` (sweep points) leaves out what only people read: the Bode data, the
    contact port's perceived stiffness and the sampled loop's frequency response; ``loaded``:
    the loaded equilibrium and effective stiffness without the views."""
    # a sweep point (views off) needs the loaded equilibrium only for a stiffness requirement
    # or, with hardware sections, for its stiffness column (the others read it at rest)
    loaded = loaded or views or "max_stiffness_error" in (
        case.document.get("requirements") or {}) or any(
        case.document.get(name) for name in ("implementation", "plant", "sensor", "environment"))
    head = loop_verdict(case, environment_margin, loaded=loaded)
    loop, verdict, k_d = head.loop, head.verdict, case.impedance.stiffness
    if verdict.a is None:
        reason = "the loop is not built ((28) needs J^T K_d J < P): nothing is meaningful"
        return AnalysisResult(case.kind, case.name, case.variant, False, verdict.eigenvalues,
                              {"q": None, "x": None, "x_d": None, "reason": reason}, None,
                              k_d.tolist(), verdict.checks, None, not_meaningful=reason)
    checks, extra, ideal, running = head.checks, head.extra, head.ideal, head.running
    reason, equilibrium, effective = head.reason, head.equilibrium, head.effective
    required, response = requirement_checks(running, case, effective, extra)
    extra["requirements"] = requirements_json(case)
    if case.kind == "urdf":
        extra["joint_limits"] = (
            {"joint": None, "reason": reason} if equilibrium["q"] is None else
            limit_distances(loop.model.model, equilibrium["q"], margin_of(case.document)))
    if not views:
        return AnalysisResult(case.kind, case.name, case.variant, verdict.stable,
                              verdict.eigenvalues, equilibrium, effective, k_d.tolist(),
                              checks + required, None, {"x0": loop.x0.tolist(), **extra},
                              not_meaningful=reason,
                              sampled_eigenvalues=running.eigenvalues if running.period
                              else None)
    z_values, sampled_response = sampled_views(running, extra)
    return AnalysisResult(
        kind=case.kind,
        name=case.name,
        variant=case.variant,
        stable=verdict.stable,
        eigenvalues=verdict.eigenvalues,
        equilibrium=equilibrium,
        effective_stiffness=effective,
        desired_stiffness=k_d.tolist(),
        checks=checks + required,
        frequency_response=axis_responses(verdict.a, verdict.b, output_rows(loop)[0],
                                          verdict.eigenvalues, case, ideal.label),
        extra={"x0": loop.x0.tolist(), "series_stiffness": series_stiffness(loop).tolist(),
               "contact_port": contact_port(loop, verdict), **extra},
        not_meaningful=reason,
        sampled_eigenvalues=z_values,
        sampled_frequency_response=sampled_response,
        step_response=response,
    )


def contact_port(loop: CartesianLoop, verdict: LinearVerdict) -> dict:
    """Where the load acts, what ``effective_stiffness`` compares, and the perceived static
    stiffness at the load's point (analysis/ports.py)."""
    perceived = perceived_stiffness(loop, verdict.a, verdict.b)
    tip = loop.contact is None
    compares = ("the tip pose x per tip wrench, against K_d" if tip else
                "the tip pose x per wrench at " + contact_label(loop.contact)
                + "; K_d is the tip's desired stiffness and is not comparable: see "
                "contact_port.perceived for the stiffness felt at the point")
    return {"point": contact_label(loop.contact), "effective_stiffness_compares": compares,
            "perceived": perceived.to_json_dict(), "summary": perceived.summary()}


def effective_stiffness(loop: CartesianLoop, z_eq: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
    """(dx/dF)^-1 at the equilibrium: implicit-function derivative of the static equations."""
    a, b = loop.linearize(z_eq, f_ext)
    n = loop.n
    jac = loop.model.kinematics(loop.split(z_eq)[0]).jacobian
    compliance = jac @ -np.linalg.solve(a, b)[:n]
    return np.linalg.inv(compliance)


def series_stiffness(loop: CartesianLoop) -> np.ndarray:
    """(K_d^-1 + J P^-1 J^T)^-1 at q0: admittance in series with the PD, to first order."""
    jac = loop.model.kinematics(loop.q0).jacobian
    compliance = np.linalg.inv(loop.impedance.stiffness) + jac @ np.linalg.solve(loop.p, jac.T)
    return np.linalg.inv(compliance)


def axis_responses(a, b, c_x, eigenvalues, case: PlanarCase | UrdfCase,
                   label: str = "loop") -> FrequencyResponse:
    """x_i/F_i per Cartesian axis next to the desired (Lambda_d s^2 + D_d s + K_d)^-1 diagonal;
    no achieved response where the loop is not stable."""
    omega = frequency_grid(eigenvalues)
    g = frequency_response(a, b, c_x, np.zeros((c_x.shape[0], b.shape[1])), omega)
    imp = case.impedance
    s = 1j * omega[:, None, None]
    desired = np.linalg.inv(imp.inertia * s**2 + imp.damping * s + imp.stiffness)
    stable = is_hurwitz(eigenvalues)
    return FrequencyResponse(omega, np.diagonal(g, axis1=1, axis2=2) if stable else None,
                             np.diagonal(desired, axis1=1, axis2=2), case.axes,
                             None if stable else f"the {label} is not stable: its frequency "
                             "response is not meaningful")


def positive_gains(loop: CartesianLoop) -> Check:
    mass = loop.model.dynamics(loop.q0, np.zeros(loop.n)).mass
    p_min, d_min = min_symmetric_eig(loop.p), min_symmetric_eig(loop.joint_damping(mass))
    return Check("positive_gains", p_min > 0 and d_min > 0,
                 f"smallest eigenvalue of P {p_min:.6g}, of D(q0) {d_min:.6g}",
                 {"p_min_eig": p_min, "d_min_eig": d_min})


def inertia_condition(loop: CartesianLoop) -> Check:
    """Symmetric part of Lambda_d - J_b^-T Lambda_c positive definite at x_0 (analogue of
    M_d > M)."""
    kin, dyn = loop.model.terms(loop.q0, np.zeros(loop.n))
    coupling = dyn.coupling @ loop.setpoint_inverse(kin.jacobian)  # Lambda_c = M_c J^-1 (J^#)
    effective = loop.impedance.inertia - np.linalg.solve(kin.base_jacobian.T, coupling)
    smallest = min_symmetric_eig(effective)
    word = "positive definite" if smallest > 0 else "not positive definite"
    detail = (f"sym(Lambda_d - J_b^-T Lambda_c) at x_0 is {word}: smallest eigenvalue "
              f"{smallest:.6g}")
    values = {"min_eig": smallest, "matrix": effective.tolist()}
    if smallest <= 0:
        scale, suggested = smallest_passing_inertia(loop.impedance.inertia,
                                                    loop.impedance.inertia - effective)
        diagonal = np.allclose(suggested, np.diag(np.diag(suggested)))
        shown_inertia = ([float(f"{v:.6g}") for v in np.diag(suggested)] if diagonal
                         else "the matrix in values.suggested_inertia")
        detail += (f"; the smallest passing impedance.inertia is Lambda_d scaled by "
                   f"{scale:.6g}: just above {shown_inertia}")
        values["suggested_inertia"] = suggested.tolist()
        values["suggested_scale"] = scale
    return Check("inertia_condition", smallest > 0, detail, values)


def smallest_passing_inertia(inertia: np.ndarray, reflected: np.ndarray):
    """(s, s Lambda_d): the least s for which sym(s Lambda_d - A) is positive semi-definite
    (A = J_b^-T Lambda_c, the arm's inertia as the admittance sees it); any larger s passes.
    s is the largest eigenvalue of the pencil (sym A, Lambda_d): L^-1 sym(A) L^-T, L L^T =
    Lambda_d."""
    chol = np.linalg.cholesky(inertia)
    pencil = np.linalg.solve(chol, np.linalg.solve(chol, (reflected + reflected.T) / 2).T)
    scale = float(np.linalg.eigvalsh((pencil + pencil.T) / 2)[-1])
    return scale, scale * inertia


def stiffness_bound(loop: CartesianLoop) -> Check:
    """J^T K_d J < P at q0, needed to solve (27)."""
    jac = loop.model.kinematics(loop.q0).jacobian
    smallest = min_symmetric_eig(loop.p - jac.T @ loop.impedance.stiffness @ jac)
    return Check("stiffness_bound", smallest > 0,
                 f"P - J^T K_d J at q0: smallest eigenvalue {smallest:.6g} "
                 f"({'positive definite' if smallest > 0 else 'not positive definite'})",
                 {"min_eig": smallest})


def jacobian_condition(loop: CartesianLoop) -> Check:
    kin = loop.model.kinematics(loop.q0)
    cond_j, cond_b = float(np.linalg.cond(kin.jacobian)), float(np.linalg.cond(kin.base_jacobian))
    ok = max(cond_j, cond_b) < CONDITION_LIMIT
    return Check("jacobian_condition", ok,
                 f"cond(J) = {cond_j:.4g}, cond(J_b) = {cond_b:.4g} at q0 (limit "
                 f"{CONDITION_LIMIT:g})", {"cond_j": cond_j, "cond_jb": cond_b})
