"""Redundant arms (n > m): the set-point map q_d(x_d) with its posture task and its J^#."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fts_analysis.analysis.nullspace import nullspace_modes
from fts_analysis.api import analyze, closed_loop
from fts_analysis.case.document import build_case, load_case
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import CaseError
from fts_analysis.loops.setpoint import nullspace_basis

PLANAR4 = {
    "kind": "planar", "name": "planar 4-link",
    "robot": {"link_lengths": [0.4, 0.4, 0.4, 0.3], "link_masses": [1.0, 1.0, 1.0, 0.5],
              "q0": [0.7853981633974483, -1.0, -0.6, 0.8]},
    "impedance": {"inertia": [5.0, 5.0, 5.0], "damping": [31.3, 31.3, 9.9],
                  "stiffness": [100.0, 100.0, 10.0]},
    "position_controller": {"p": [5000.0, 5000.0, 2000.0, 1000.0], "damping_ratio": 0.7},
    "load": {"force": [1.0, 0.0, 0.0]},
}


def planar4(**sections):
    doc = {k: dict(v) if isinstance(v, dict) else v for k, v in PLANAR4.items()}
    for key, value in sections.items():
        section, name = key.split("__")
        doc.setdefault(section, {})[name] = value
    return build_case(validate_document(doc))


def test_generalized_inverse_is_the_derivative_of_the_map():
    """dq_d/dx_d by central differences of the map itself (h = 2e-5: truncation and the map's
    1e-12 residual each give < 1e-7 of the entries, which reach 6) equals
    J^# at q0 and at a point away from it; J J^# = I, Z^T J^# = 0; at q0 J^# is the
    M(q0)-weighted pseudo-inverse M^-1 J^T (J M^-1 J^T)^-1 (closed form, to 1e-12)."""
    loop = closed_loop(planar4())
    smap = loop.setpoint_map
    h = 2e-5
    for x in (loop.x0, loop.x0 + np.array([0.05, -0.03, 0.1])):
        q = smap.solve(x)
        kin = loop.model.kinematics(q)
        numeric = np.column_stack([(smap.solve(x + h * e) - smap.solve(x - h * e)) / (2 * h)
                                   for e in np.eye(3)])
        inverse = smap.inverse(kin.jacobian)
        assert np.abs(numeric - inverse).max() < 2e-7 * np.abs(inverse).max()
        assert np.abs(kin.jacobian @ inverse - np.eye(3)).max() < 1e-12
        assert np.abs(smap.posture_rows @ inverse).max() < 1e-12
        assert np.abs(kin.x - x).max() < 1e-11
    kin, dyn = loop.model.terms(loop.q0, np.zeros(4))
    m_inv_jt = np.linalg.solve(dyn.mass, kin.jacobian.T)
    weighted = m_inv_jt @ np.linalg.inv(kin.jacobian @ m_inv_jt)
    assert np.abs(smap.inverse(kin.jacobian) - weighted).max() < 1e-12


def test_posture_stiffness_sets_the_weighting():
    """[nullspace] stiffness = I gives the Moore-Penrose pseudo-inverse at q0."""
    loop = closed_loop(planar4(nullspace__stiffness=[1.0, 1.0, 1.0, 1.0]))
    jac = loop.model.kinematics(loop.q0).jacobian
    assert np.abs(loop.setpoint_map.inverse(jac) - np.linalg.pinv(jac)).max() < 1e-12


def test_linearization_at_rest_matches_finite_differences():
    """The closed form with J^# in place of J^-1, against central differences of the nonlinear
    right-hand side (relative 1e-5: the differences' own error is ~1e-7)."""
    for variant in ("basic", "compensated"):
        loop = closed_loop(planar4(admittance__variant=variant))
        a, b = loop.linearize_at_rest()
        a_fd, b_fd = loop.linearize(loop.rest_state(), np.zeros(3), step=1e-5)
        assert np.abs(a - a_fd).max() < 1e-5 * np.abs(a).max()
        assert np.abs(b - b_fd).max() < 1e-5 * np.abs(b).max()


def test_nullspace_modes_decay_in_the_nonlinear_loop():
    """A small self-motion offset of q (x_d at x_0): the nonlinear loop (solve_ivp, an
    independent route) follows exp(A t) of the closed-form linearization to 2% over 0.05 s,
    and the fast null-space modes (|Re| ~ 250 1/s) have removed most of the offset by then."""
    from scipy.linalg import expm

    loop = closed_loop(planar4())
    a, _ = loop.linearize_at_rest()
    modes, shares = nullspace_modes(loop, a)
    assert modes.size == 2 and np.all(modes.real < -100) and shares.min() > 0.3
    basis = nullspace_basis(loop.model.kinematics(loop.q0).jacobian)
    dz = np.zeros(a.shape[0])
    dz[:4] = 1e-3 * basis[:, 0]
    sol = solve_ivp(loop.rhs, (0.0, 0.05), loop.rest_state() + dz, args=(np.zeros(3),),
                    method="LSODA", rtol=1e-8, atol=1e-12, jac=lambda t, z, f: a)
    nonlinear = sol.y[:, -1] - loop.rest_state()
    linear = expm(a * 0.05) @ dz
    assert np.abs(nonlinear - linear).max() < 0.02 * np.abs(linear).max()
    assert abs(basis[:, 0] @ nonlinear[:4]) < 0.2 * 1e-3


def test_analyze_reports_and_checks_the_nullspace_modes():
    result = analyze(planar4())
    names = [c.name for c in result.checks]
    assert "nullspace_stable" in names and result.passed
    assert len(result.eigenvalues) == 2 * 4 + 2 * 3


def test_step_response_matches_the_series_stiffness():
    """Basic (24), no gravity (so g_b(q_d) = g_b(q)): the achieved stiffness is the series of
    K_d and the PD seen at the tip, (K_d^-1 + J P^-1 J^T)^-1 at q0 (computed here; within
    1e-3 relative: the equilibrium moves the configuration by ~1e-2 rad)."""
    case = planar4(robot__gravity=0.0)
    result = analyze(case)
    loop = closed_loop(case)
    jac = loop.model.kinematics(loop.q0).jacobian
    series = np.linalg.inv(np.linalg.inv(case.impedance.stiffness)
                           + jac @ np.linalg.solve(case.controller.p, jac.T))
    assert np.abs(np.array(result.effective_stiffness) - series).max() < 1e-3 * 100


def test_nullspace_on_a_non_redundant_arm_is_refused():
    doc = validate_document({**PLANAR4, "robot": {**PLANAR4["robot"],
                             "link_lengths": [0.5, 0.5, 0.5], "link_masses": [1.0] * 3,
                             "q0": [0.78, -1.57, 0.78]},
                             "position_controller": {"p": [5e3, 5e3, 1e3],
                                                     "damping_ratio": 0.7},
                             "nullspace": {"stiffness": [1.0, 1.0, 1.0]}})
    with pytest.raises(CaseError, match="nullspace.stiffness.*no null space"):
        build_case(doc)


PAPER_L_EIGENVALUES = [  # analyze paper-L --json before redundancy was added (commit 4473c04)
    (-227.5976226593977, 206.06970670703654), (-215.8675117705163, 32.990321239641894),
    (-61.58310196783635, 25.1153160811668), (-0.9900270930394338, 1.009937725077139),
    (-3.12878047660598, 3.203290666364204), (-3.1299385887521107, 3.195118899619162)]
# Round-off, not a change of the code: LAPACK's dgeev is backward stable (exact eigenvalues of
# A + E with ||E|| about eps ||A||_2 = 7e-11, ||A||_2 = 3.2e5 from the PD gains), so to first
# order an eigenvalue moves by kappa(lambda) eps ||A||_2: at most 4.5e-10 of |lambda| over
# these six (eigenvalue condition numbers up to 1.4e3, |lambda| down to 1.4), 1e-9 with room.
# A itself is assembled through BLAS products, whose last bits depend on the kernel as well.
# Measured: up to 9e-13 of |lambda| between OpenBLAS's Haswell, SandyBridge, Nehalem and
# Prescott kernels and the machine that wrote these numbers.
EIGENVALUE_RTOL = 1e-9


def test_non_redundant_arm_keeps_todays_numbers():
    """n = m: no set-point map object, f^-1 and J^-1 as before; paper-L's eigenvalues equal
    the ones of the code before this change to round-off (EIGENVALUE_RTOL)."""
    loop = closed_loop(load_case("paper-L"))
    assert loop.setpoint_map is None and not loop.redundant
    eigenvalues = analyze(load_case("paper-L")).eigenvalues
    upper = np.sort_complex(eigenvalues[eigenvalues.imag > 0])  # one of each conjugate pair
    assert eigenvalues.size == 2 * upper.size == 2 * len(PAPER_L_EIGENVALUES)  # none real
    expected = np.sort_complex([complex(re, im) for re, im in PAPER_L_EIGENVALUES])
    np.testing.assert_allclose(upper, expected, rtol=EIGENVALUE_RTOL, atol=0.0)
