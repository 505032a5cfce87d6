"""Section III proofs, derived with sympy: the Lyapunov function and the passivity storage function.

The closed loop is re-derived here from its parts, (7) PD, (8) plant, (9) base force and the
admittance (13) or (18), so that (14)-(15) are a result and not an input. The time derivatives
of both functions along that loop are then compared with the paper's expressions.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

M, M_d, D_d, K_d, P, D, F = sp.symbols("M M_d D_d K_d P D F_ext", positive=True)
x, x_d, v, v_d, x0 = sp.symbols("x x_d xdot xdot_d x_0", real=True)


@dataclass(frozen=True)
class Proof:
    """A verified identity V' = expected along the closed loop.

    ``function`` is V, ``derivative`` the simplified V' the derivation found, ``holds`` whether
    V' minus the paper's expression simplifies to zero. ``mass_form`` and ``stiffness_form`` are
    the Hessians of V in the velocities and positions, as functions of the parameters.
    """

    name: str
    function: sp.Expr
    derivative: sp.Expr
    expected: sp.Expr
    holds: bool
    mass_form: sp.Matrix
    stiffness_form: sp.Matrix


def admittance_stiffness(variant: str) -> sp.Expr:
    """K_d for (13), K_d P / (P - K_d) for (18)."""
    return K_d if variant == "basic" else K_d * P / (P - K_d)


def closed_loop(variant: str) -> tuple[sp.Expr, sp.Expr]:
    """Accelerations (x'', x_d'') of the loop assembled from (7), (8), (9) and (13)/(18)."""
    force = -P * (x - x_d) - D * (v - v_d)  # (7)
    ddx = (force + F) / M  # (8)
    f_b = F - M * ddx  # (9)
    k_a = admittance_stiffness(variant)
    ddx_d = (f_b - D_d * v_d - k_a * (x_d - x0)) / (M_d - M)  # (13) / (18)
    return sp.simplify(ddx), sp.simplify(ddx_d)


def _time_derivative(function: sp.Expr, variant: str) -> sp.Expr:
    ddx, ddx_d = closed_loop(variant)
    rates = {x: v, x_d: v_d, v: ddx, v_d: ddx_d}
    return sp.simplify(sum(sp.diff(function, s) * rate for s, rate in rates.items()))


def _forms(function: sp.Expr, subs: dict) -> tuple[sp.Matrix, sp.Matrix]:
    return (
        sp.simplify(sp.hessian(function, (v, v_d))),
        sp.simplify(sp.hessian(function.subs(subs), (x, x_d))),
    )


@lru_cache(maxsize=None)
def lyapunov_proof(variant: str) -> Proof:
    """V of Section III about the equilibrium (16)-(17) under a constant F_ext.

    V = 1/2 [x~', x~_d']^T diag(M, M_d - M) [..] + 1/2 [x~, x~_d]^T [[P, -P], [-P, P + K]] [..],
    with K the admittance stiffness; expected V' = -D_d x_d'^2 - D (x' - x_d')^2.
    """
    k_a = admittance_stiffness(variant)
    xd_hat = x0 + F / k_a  # (16), with K_d replaced by the admittance stiffness
    x_hat = xd_hat + F / P  # (17)
    e, e_d = x - x_hat, x_d - xd_hat
    function = (
        (M * v**2 + (M_d - M) * v_d**2) / 2
        + (P * e**2 - 2 * P * e * e_d + (P + k_a) * e_d**2) / 2
    )
    expected = -D_d * v_d**2 - D * (v - v_d) ** 2
    derivative = _time_derivative(function, variant)
    mass_form, stiffness_form = _forms(function, {})
    return Proof("lyapunov", function, derivative, expected,
                 sp.simplify(derivative - expected) == 0, mass_form, stiffness_form)


@lru_cache(maxsize=None)
def storage_proof(variant: str) -> Proof:
    """The passivity storage function of Section III, input F_ext and output x'.

    S = 1/2 M x'^2 + 1/2 (M_d - M) x_d'^2 + 1/2 P (x - x_d)^2 + 1/2 K (x_d - x_0)^2;
    expected S' = -D_d x_d'^2 - D (x' - x_d')^2 + x' F_ext.
    """
    k_a = admittance_stiffness(variant)
    function = (
        (M * v**2 + (M_d - M) * v_d**2) / 2
        + (P * (x - x_d) ** 2 + k_a * (x_d - x0) ** 2) / 2
    )
    expected = -D_d * v_d**2 - D * (v - v_d) ** 2 + v * F
    derivative = _time_derivative(function, variant)
    mass_form, stiffness_form = _forms(function, {x0: 0})
    return Proof("storage", function, derivative, expected,
                 sp.simplify(derivative - expected) == 0, mass_form, stiffness_form)


def evaluate_forms(proof: Proof, values: dict[str, float]) -> tuple[list[list[float]], ...]:
    """The two Hessians of ``proof`` at numeric parameters (keys M, M_d, D_d, K_d, P, D)."""
    subs = {sym: values[sym.name] for sym in (M, M_d, D_d, K_d, P, D)}
    return tuple(
        [[float(entry) for entry in row] for row in form.subs(subs).tolist()]
        for form in (proof.mass_form, proof.stiffness_form)
    )


s, omega = sp.symbols("s omega", real=True)


@dataclass(frozen=True)
class VelocityAdmittance:
    """x'/F_ext = s N(s) / Delta(s) of the loop derived in ``closed_loop`` (zero initial state).

    ``characteristic`` lists Delta's coefficients from s^4 down to s^0, ``numerator`` N's
    (x/F_ext = N(s) / Delta(s)) from s^2 down to s^0. ``dissipation`` holds
    (c2, c1, c0) with Re G(jw) |Delta(jw)|^2 = w^2 (c2 w^4 + c1 w^2 + c0); ``compliance`` is
    the static x/F_ext = N(0)/Delta(0). All are expressions in M, M_d, D_d, K_d, P, D.
    """

    characteristic: tuple
    dissipation: tuple
    compliance: sp.Expr
    numerator: tuple


@lru_cache(maxsize=None)
def velocity_admittance(variant: str) -> VelocityAdmittance:
    """Transfer function of the 1-DOF loop and the even polynomial behind its passivity."""
    ddx, ddx_d = closed_loop(variant)
    big_x, big_xd = sp.symbols("X X_d")
    laplace = {x: big_x, v: s * big_x, x_d: big_xd, v_d: s * big_xd, F: 1, x0: 0}
    solution = sp.solve([s**2 * big_x - ddx.subs(laplace), s**2 * big_xd - ddx_d.subs(laplace)],
                        [big_x, big_xd], dict=True)[0]
    numerator, denominator = sp.fraction(sp.cancel(sp.together(solution[big_x])))
    characteristic = tuple(sp.Poly(sp.expand(denominator), s).all_coeffs())
    if len(characteristic) != 5:
        raise AssertionError(f"expected a quartic characteristic polynomial, got {characteristic}")
    real_part = sp.expand(sp.re(sp.expand(sp.I * omega * numerator.subs(s, sp.I * omega)
                                          * denominator.subs(s, -sp.I * omega))))
    by_power = sp.Poly(real_part, omega).all_coeffs()[::-1] + [0] * 7
    if any(sp.simplify(by_power[k]) != 0 for k in (0, 1, 3, 5)) or len(
            sp.Poly(real_part, omega).all_coeffs()) > 7:
        raise AssertionError(f"Re G(jw) numerator is not w^2 times a quadratic in w^2: {real_part}")
    compliance = sp.simplify(numerator.subs(s, 0) / denominator.subs(s, 0))
    top = sp.Poly(sp.expand(numerator), s).all_coeffs()
    if len(top) > 3:
        raise AssertionError(f"expected x/F_ext's numerator of degree <= 2, got {numerator}")
    return VelocityAdmittance(characteristic, (by_power[6], by_power[4], by_power[2]), compliance,
                              tuple([0] * (3 - len(top)) + top))


def numeric_functions(variant: str) -> dict:
    """NumPy functions of (M, M_d, D_d, K_d, P, D) for vectorised 1-DOF sweeps.

    Keys: ``characteristic`` (5 coefficients), ``dissipation`` (c2, c1, c0), ``compliance``,
    and per proof (lyapunov, storage) the 2x2 ``*_mass_form`` and ``*_stiffness_form``.
    """
    parameters = (M, M_d, D_d, K_d, P, D)
    admittance = velocity_admittance(variant)
    functions = {
        "characteristic": sp.lambdify(parameters, list(admittance.characteristic), "numpy"),
        "dissipation": sp.lambdify(parameters, list(admittance.dissipation), "numpy"),
        "compliance": sp.lambdify(parameters, admittance.compliance, "numpy"),
    }
    for proof in (lyapunov_proof(variant), storage_proof(variant)):
        for label, form in (("mass_form", proof.mass_form),
                            ("stiffness_form", proof.stiffness_form)):
            entries = [form[0, 0], form[0, 1], form[1, 1]]
            functions[f"{proof.name}_{label}"] = sp.lambdify(parameters, entries, "numpy")
    return functions
