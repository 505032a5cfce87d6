"""The tiny-matrix closed forms against NumPy / the eigen-decomposition route."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fts_analysis.loops.cartesian import double_diagonalization_damping
from fts_analysis.numerics import small

entries = st.floats(min_value=-10, max_value=10)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_inverse_and_solve(n):
    rng = np.random.default_rng(n)
    a = rng.normal(size=(n, n)) + n * np.eye(n)
    b = rng.normal(size=(n, 2))
    np.testing.assert_allclose(small.inv(a), np.linalg.inv(a), rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(small.solve(a, b), np.linalg.solve(a, b), rtol=1e-11, atol=1e-12)


def test_singular_inverse_raises():
    with pytest.raises(np.linalg.LinAlgError):
        small.inv(np.ones((3, 3)))


@settings(max_examples=200, deadline=None)
@given(arrays(float, (3, 3), elements=entries), st.floats(min_value=1e-3, max_value=1e3))
def test_sqrtm_of_spd_matrices(g, shift):
    s = g @ g.T + shift * np.eye(3)
    k, w = np.linalg.eigh(s)
    expected = (w * np.sqrt(k)) @ w.T
    # Cayley-Hamilton loses accuracy with the spread of the eigenvalues: forward error
    # ~ eps cond(S) |sqrt(S)| (seen: 1.5e-10 |sqrt(S)| at cond 3e5); allow 10x that.
    cond = k.max() / k.min()
    np.testing.assert_allclose(small.sqrtm_spd(s), expected, rtol=1e-8,
                               atol=max(1e-10, 10 * np.finfo(float).eps * cond) * np.sqrt(k.max()))


def test_sqrtm_with_repeated_eigenvalues():
    for s in (np.diag([4.0, 4.0, 9.0]), 7.0 * np.eye(3), np.diag([1e4, 1.0, 1.0])):
        np.testing.assert_allclose(small.sqrtm_spd(s) @ small.sqrtm_spd(s), s, rtol=1e-10)


@settings(max_examples=100, deadline=None)
@given(arrays(float, (3, 3), elements=entries))
def test_cholesky(g):
    a = g @ g.T + 0.5 * np.eye(3)
    np.testing.assert_allclose(small.cholesky(a), np.linalg.cholesky(a), rtol=1e-9, atol=1e-12)


def test_double_diagonalization_diagonalizes_both():
    rng = np.random.default_rng(4)
    g = rng.normal(size=(3, 3))
    mass, p, zeta = g @ g.T + 0.1 * np.eye(3), np.diag([5e3, 5e3, 1e3]), 0.7
    d = double_diagonalization_damping(mass, p, zeta)
    # generalized eigenvectors V: V^T M V = I, V^T P V = diag(k); then V^T D V = 2 zeta sqrt(k)
    from scipy.linalg import eigh

    k, v = eigh(p, mass)
    np.testing.assert_allclose(v.T @ d @ v, np.diag(2 * zeta * np.sqrt(k)), atol=1e-8 * k.max())
