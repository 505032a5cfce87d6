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
