"""Linear tools against textbook systems."""

import numpy as np
import pytest

from fts_analysis.analysis.linear import frequency_response, is_hurwitz, positive_real_test


def tf_to_ss(num, den):
    """Controllable canonical form of a strictly proper SISO transfer function."""
    den = np.asarray(den, float) / den[0]
    num = np.asarray(num, float) / 1.0
    n = len(den) - 1
    a = np.zeros((n, n))
    a[:-1, 1:] = np.eye(n - 1)
    a[-1] = -den[:0:-1]
    b = np.zeros((n, 1))
    b[-1] = 1
    c = np.zeros((1, n))
    c[0, : len(num)] = num  # ascending powers
    return a, b, c, np.zeros((1, 1))


@pytest.mark.parametrize(("num", "den", "passive"), [
    ([1.0], [1.0, 1.0], True),              # 1/(s+1)
    ([0.0, 1.0], [1.0, 0.5, 4.0], True),    # s/(s^2+0.5s+4): a damped mass-spring velocity
    ([1.0], [1.0, 2.0, 1.0], False),        # 1/(s+1)^2: phase below -90 deg
    ([1.0, -0.2], [1.0, 3.0, 2.0], False),  # (1 - 0.2 s)/((s+1)(s+2)): Re < 0 at high w
])
def test_positive_real_test_on_known_systems(num, den, passive):
    a, b, c, d = tf_to_ss(num, den)
    s = 1j * np.array([0.3, 2.0])
    expected = np.polyval(num[::-1], s) / np.polyval(den, s)
    np.testing.assert_allclose(frequency_response(a, b, c, d, s.imag)[:, 0, 0], expected)
    assert positive_real_test(a, b, c, d, np.linalg.eigvals(a)).passive == passive


def test_hurwitz():
    assert is_hurwitz(np.array([-1 + 2j, -1 - 2j, -0.1]))
    assert not is_hurwitz(np.array([-1.0, 0.0]))
    assert not is_hurwitz(np.array([-1.0, 1e-3]))


def random_mechanical_system(rng, circulatory: bool, skewed_output: bool):
    """M q'' + D q' + K q = B u, y = B^T q' (+ noise): passive unless D or C is perturbed."""
    k, m = int(rng.integers(2, 5)), int(rng.integers(1, 4))
    mass, stiff, damp = (x @ x.T + 0.1 * np.eye(k) for x in rng.normal(size=(3, k, k)))
    if circulatory:
        damp = damp + 0.3 * rng.normal(size=(k, k))
    b_q = rng.normal(size=(k, m))
    m_inv = np.linalg.inv(mass)
    a = np.block([[np.zeros((k, k)), np.eye(k)], [-m_inv @ stiff, -m_inv @ damp]])
    b = np.vstack([np.zeros((k, m)), m_inv @ b_q])
    c = np.hstack([np.zeros((m, k)), b_q.T])
    if skewed_output:
        c = c + 0.2 * rng.normal(size=c.shape)
    return a, b, c, np.zeros((m, m))


def test_hamiltonian_passivity_verdict_matches_a_dense_frequency_grid():
    """Second route: min Hermitian eigenvalue on 20,000 log-spaced frequencies (4 decades out)."""
    rng = np.random.default_rng(1)
    verdicts = []
    for trial in range(120):
        a, b, c, d = random_mechanical_system(rng, trial % 2 == 1, trial % 3 == 0)
        eigenvalues = np.linalg.eigvals(a)
        if not is_hurwitz(eigenvalues):
            continue
        test = positive_real_test(a, b, c, d, eigenvalues)
        omega = np.logspace(np.log10(np.abs(eigenvalues).min()) - 4,
                            np.log10(np.abs(eigenvalues).max()) + 4, 20000)
        g = frequency_response(a, b, c, d, omega)
        grid_min = np.linalg.eigvalsh((g + np.conj(np.swapaxes(g, 1, 2))) / 2)[:, 0].min()
        assert test.passive == (grid_min >= -test.tolerance)
        assert positive_real_test(a, b, c, d, eigenvalues, refine=False).passive == test.passive
        # the refined worst value is at least as deep as the grid's, to the grid's resolution
        assert test.min_hermitian_eig <= grid_min + 1e-3 * test.tolerance
        verdicts.append(test.passive)
    assert 20 < sum(verdicts) < len(verdicts) - 20  # both outcomes well represented


def test_eigenvalues_of_is_eigvals_once_per_matrix():
    """The memo returns LAPACK's own eigenvalues (bitwise), read-only, and computes a
    matrix equal in every byte once (its copy hits; a changed entry does not)."""
    from fts_analysis.analysis.linear import _eigenvalues, eigenvalues_of

    a = np.random.default_rng(7).standard_normal((9, 9))
    values = eigenvalues_of(a)
    np.testing.assert_array_equal(values, np.linalg.eigvals(a))
    assert not values.flags.writeable
    assert eigenvalues_of(a.copy()) is values
    changed = a.copy()
    changed[0, 0] += 1e-15
    assert eigenvalues_of(changed) is not values
    assert _eigenvalues.cache_info().maxsize >= 2
