"""1-DOF analysis against closed forms: eigenvalues, equilibrium (16)-(17), stiffness, proofs."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fts_analysis.analysis.one_dof import analyze_one_dof
from fts_analysis.case.document import load_case

PARAMETER_SETS = [
    # M, M_d, D_d, K_d, P, D
    (1.0, 5.0, 31.3, 100.0, 5000.0, 98.99),
    (2.0, 2.5, 3.0, 40.0, 300.0, 20.0),
    (0.5, 12.0, 80.0, 900.0, 1000.0, 5.0),
    (10.0, 11.0, 0.5, 1.0, 1e5, 1e3),
]


def case_of(m, m_d, d_d, k, p, d, variant="basic", force=1.0):
    return load_case("one-dof", [
        f"robot.mass={m!r}", f"impedance.inertia={m_d!r}", f"impedance.damping={d_d!r}",
        f"impedance.stiffness={k!r}", f"position_controller.p={p!r}",
        f"position_controller.d={d!r}", f"admittance.variant={variant}", f"load.force={force!r}"])


def characteristic_roots(m, m_d, d_d, k, p, d):
    """Roots of det of (14)-(15) in Laplace form, multiplied out by hand:
    (M s^2 + D s + P) ((M_d - M) s^2 + (D_d + D) s + K + P) - (D s + P)^2."""
    left = np.polymul([m, d, p], [m_d - m, d_d + d, k + p])
    return np.roots(np.polysub(left, np.polymul([d, p], [d, p])))


def sorted_complex(z):
    return np.array(sorted(z, key=lambda c: (round(c.real, 6), c.imag)))


@pytest.mark.parametrize("params", PARAMETER_SETS)
def test_eigenvalues_are_the_roots_of_the_characteristic_polynomial(params):
    result = analyze_one_dof(case_of(*params))
    expected = characteristic_roots(*params)
    np.testing.assert_allclose(sorted_complex(result.eigenvalues), sorted_complex(expected),
                               rtol=1e-7)


@pytest.mark.parametrize("params", PARAMETER_SETS)
@pytest.mark.parametrize("force", [1.0, -3.5])
def test_equilibrium_is_eq_16_17(params, force):
    m, m_d, d_d, k, p, d = params
    result = analyze_one_dof(case_of(*params, force=force))
    # Tolerance 1e-9: the equilibrium is solved from A, whose condition number reaches 1e6 here.
    assert result.equilibrium["x_d"] == pytest.approx(force / k, rel=1e-9)  # (16)
    assert result.equilibrium["x"] == pytest.approx((k + p) / (k * p) * force, rel=1e-9)  # (17)
    assert result.effective_stiffness == pytest.approx(k * p / (k + p), rel=1e-9)


@pytest.mark.parametrize("params", PARAMETER_SETS)
def test_compensated_variant_reaches_the_desired_stiffness(params):
    m, m_d, d_d, k, p, d = params
    result = analyze_one_dof(case_of(*params, variant="compensated", force=2.0))
    assert result.equilibrium["x"] == pytest.approx(2.0 / k, rel=1e-10)
    assert result.effective_stiffness == pytest.approx(k, rel=1e-10)
    # stable and every Section III check holds; the [requirements] judge the response too:
    # (0.5, 12, 80, 900, 1000, 5) rings at 46 rad/s against the desired 8 rad/s (K_d close to
    # P with a light D) and rightly fails response_fidelity (error 1.42)
    stability = [c for c in result.checks if c.name not in ("response_fidelity", "decay_rate")]
    assert result.stable and all(c.passed for c in stability)


positive = st.floats(min_value=0.1, max_value=1e3)


@settings(max_examples=150, deadline=None)
@given(m=positive, m_d=positive, d_d=positive, k=positive, p=positive, d=positive)
def test_stable_exactly_when_target_inertia_exceeds_the_mass(m, m_d, d_d, k, p, d):
    assume(abs(m_d - m) > 1e-3 * m)
    result = analyze_one_dof(case_of(m, m_d, d_d, k, p, d))
    assert result.stable == (m_d > m)
    checks = {c.name: c.passed for c in result.checks}
    assert checks["inertia_condition"] == (m_d > m)
    # The numerical positive-real test agrees with the symbolic storage-function verdict.
    symbolic = checks["storage_derivative"] and checks["storage_bounded_below"]
    assert checks["passive"] == symbolic


def test_proof_checks_hold_and_fail_where_the_paper_says():
    good = {c.name: c for c in analyze_one_dof(case_of(*PARAMETER_SETS[0])).checks}
    for name in ("lyapunov_derivative", "lyapunov_positive_definite", "storage_derivative",
                 "storage_bounded_below", "passive"):
        assert good[name].passed, name
    # Velocity form diag(M, M_d - M): smallest eigenvalue min(M, M_d - M) = 1 here.
    assert good["lyapunov_positive_definite"].values["velocity_form_min_eig"] == pytest.approx(1.0)
    bad = {c.name: c for c in analyze_one_dof(case_of(2.0, 1.0, 3.0, 40.0, 300.0, 20.0)).checks}
    assert not bad["lyapunov_positive_definite"].passed
    assert bad["lyapunov_positive_definite"].values["velocity_form_min_eig"] == pytest.approx(-1.0)
    assert not bad["passive"].passed and not bad["stable"].passed


@pytest.mark.parametrize(("overrides", "failing"), [
    (["impedance.inertia=1.0"], {"inertia_condition", "stable"}),
    (["admittance.variant=compensated", "impedance.stiffness=5000"],
     {"stiffness_bound", "stable"}),
    (["admittance.variant=compensated", "impedance.stiffness=6000"], {"stiffness_bound"}),
])
def test_degenerate_and_infeasible_designs_fail_named_checks(overrides, failing):
    result = analyze_one_dof(load_case("one-dof", overrides))
    names = {c.name for c in result.checks if not c.passed}
    assert failing <= names
    assert not result.passed and not result.stable


def test_frequency_response_matches_the_transfer_function():
    params = PARAMETER_SETS[1]
    m, m_d, d_d, k, p, d = params
    result = analyze_one_dof(case_of(*params))
    fr = result.frequency_response
    s = 1j * fr.omega
    # x/F from (14)-(15): ((M_d - M) s^2 + (D_d + D) s + K + P) / characteristic polynomial
    num = (m_d - m) * s**2 + (d_d + d) * s + k + p
    den = (m * s**2 + d * s + p) * num - (d * s + p) ** 2
    np.testing.assert_allclose(fr.achieved[:, 0], num / den, rtol=1e-9)
    np.testing.assert_allclose(fr.desired[:, 0], 1 / (m_d * s**2 + d_d * s + k), rtol=1e-12)
