"""The sympy layer: the proofs hold for the paper's loop and catch a wrong one."""

import sympy as sp

from fts_analysis.symbolic import section3 as s3


def test_closed_loop_derivation_reproduces_eq_14_15():
    ddx, ddx_d = s3.closed_loop("basic")
    # (14): M x'' + D (x' - x_d') + P (x - x_d) = F_ext
    assert sp.simplify(s3.M * ddx + s3.D * (s3.v - s3.v_d) + s3.P * (s3.x - s3.x_d) - s3.F) == 0
    # (15): (M_d - M) x_d'' + D_d x_d' + K_d (x_d - x_0) = P (x - x_d) + D (x' - x_d')
    lhs = (s3.M_d - s3.M) * ddx_d + s3.D_d * s3.v_d + s3.K_d * (s3.x_d - s3.x0)
    assert sp.simplify(lhs - s3.P * (s3.x - s3.x_d) - s3.D * (s3.v - s3.v_d)) == 0


def test_both_proofs_hold_for_both_variants():
    for variant in ("basic", "compensated"):
        assert s3.lyapunov_proof(variant).holds
        assert s3.storage_proof(variant).holds


def test_the_derivation_detects_a_wrong_storage_function():
    # With the basic stiffness K_d in the storage function but the compensated loop (18),
    # the derivative picks up a cross term and must not match the paper's expression.
    wrong = (s3.M * s3.v**2 + (s3.M_d - s3.M) * s3.v_d**2) / 2 + (
        s3.P * (s3.x - s3.x_d) ** 2 + s3.K_d * (s3.x_d - s3.x0) ** 2) / 2
    derivative = s3._time_derivative(wrong, "compensated")
    expected = -s3.D_d * s3.v_d**2 - s3.D * (s3.v - s3.v_d) ** 2 + s3.v * s3.F
    assert sp.simplify(derivative - expected) != 0
