"""The general loop on the 1-DOF model against the paper's closed form (14)-(15) and (18)."""

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.loops.one_dof import PAPER_ORDER, one_dof_loop, state_space_matrices


def closed_form_matrices(m, m_d, d_d, k, p, d):
    """A, B of (14)-(15) written out by hand, states (x, x_d, x', x_d'), offsets from x_0."""
    a = np.array([
        [0, 0, 1, 0],
        [0, 0, 0, 1],
        [-p / m, p / m, -d / m, d / m],
        [p / (m_d - m), -(p + k) / (m_d - m), d / (m_d - m), -(d + d_d) / (m_d - m)],
    ])
    b = np.array([[0.0], [0.0], [1 / m], [0.0]])
    return a, b


@pytest.mark.parametrize("variant", ["basic", "compensated"])
@pytest.mark.parametrize("params", [(1.0, 5.0, 31.3, 100.0, 5000.0, 99.0),
                                    (2.5, 3.0, 4.0, 700.0, 900.0, 10.0),
                                    (0.3, 0.2, 1.0, 50.0, 80.0, 2.0)])
def test_assembled_loop_is_eq_14_15(variant, params):
    m, m_d, d_d, k, p, d = params
    case = load_case("one-dof", [f"robot.mass={m}", f"impedance.inertia={m_d}",
                                 f"impedance.damping={d_d}", f"impedance.stiffness={k}",
                                 f"position_controller.p={p}", f"position_controller.d={d}",
                                 f"admittance.variant={variant}"])
    k_a = k if variant == "basic" else k * p / (p - k)
    a_ref, b_ref = closed_form_matrices(m, m_d, d_d, k_a, p, d)
    a, b, _, _ = state_space_matrices(case)
    np.testing.assert_allclose(a, a_ref, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(b, b_ref, rtol=1e-14)
    # The nonlinear right-hand side of the general loop, differentiated numerically, agrees.
    loop = one_dof_loop(case)
    a_fd, b_fd = loop.linearize(loop.rest_state(), np.zeros(1), step=1e-4)
    np.testing.assert_allclose(a_fd[np.ix_(PAPER_ORDER, PAPER_ORDER)], a_ref, rtol=1e-8,
                               atol=1e-6)
    np.testing.assert_allclose(b_fd[PAPER_ORDER], b_ref, rtol=1e-8, atol=1e-10)
