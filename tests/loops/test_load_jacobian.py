"""The integrator's Newton matrix along the load's path (loops/load_jacobian.py)."""

import numpy as np

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.loops.load_jacobian import forward_differences, load_path_jacobian


def test_forward_differences_against_the_analytic_jacobian():
    rng = np.random.default_rng(0)
    a, c = rng.normal(size=(5, 5)), rng.normal(size=5)
    z, force = rng.normal(size=5), rng.normal(size=5)

    def rhs(t, y, f):  # A y + (y.y / 2) c + f: Jacobian A + c y^T
        return a @ y + 0.5 * (y @ y) * c + f

    got = forward_differences(rhs, z, force, 1e-6)
    want = a + np.outer(c, z)
    assert np.abs(got - want).max() < 1e-5  # O(step |c|): forward differences' error


def test_the_matrix_at_the_predicted_loaded_equilibrium_is_its_jacobian():
    """At z_1 = z_0 - A_0^-1 B_0 F the interpolated matrix is the Jacobian there, against the
    loop's own central-difference linearization; it cost N + 1 right-hand sides."""
    loop = api.closed_loop(load_case("paper-L"))
    force = np.asarray(load_case("paper-L").load.force, dtype=float)
    a_rest, b_rest = loop.linearize_at_rest()
    jac, spent = load_path_jacobian(loop, a_rest, b_rest, force)
    rest = loop.rest_state()
    loaded = rest - np.linalg.solve(a_rest, b_rest @ force)
    assert spent == rest.size + 1
    want = loop.linearize(loaded, force)[0]
    got = jac(0.0, loaded)
    assert np.abs(got - want).max() <= 1e-5 * np.abs(want).max()  # 7e-7 measured
    np.testing.assert_array_equal(jac(0.0, rest), a_rest)
