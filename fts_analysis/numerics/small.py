"""Dense linear algebra for the tiny matrices of the loop's hot path (sizes 1 to 3).

NumPy's linalg routines cost several microseconds per call on a 3x3 matrix, mostly in
dispatch; closed forms on Python floats cost well under one. Larger sizes (the 6-DOF arm) call
LAPACK's dgesv directly, which skips NumPy's per-call type checks, so every function here
accepts any square size.
"""

from __future__ import annotations

import math

import numpy as np


def inv(a: np.ndarray) -> np.ndarray:
    """Inverse of a square matrix; closed form (adjugate) for sizes 1 to 3."""
    n = a.shape[0]
    if n == 3:
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = a.tolist()
        d0, d1, d2 = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
        det = a0 * d0 + a1 * d1 + a2 * d2
        if det == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        return np.array([[d0, a2 * c1 - a1 * c2, a1 * b2 - a2 * b1],
                         [d1, a0 * c2 - a2 * c0, a2 * b0 - a0 * b2],
                         [d2, a1 * c0 - a0 * c1, a0 * b1 - a1 * b0]]) / det
    if n == 1:
        if a[0, 0] == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        return 1.0 / a
    return _lapack_solve(a, np.eye(n))


def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^-1 b for a square ``a`` and a vector or matrix ``b``."""
    if a.shape[0] <= 3:
        return inv(a) @ b
    return _lapack_solve(a, b)


def _lapack_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # SciPy's LAPACK loads on first use: loading a case (double_diagonalization_damping)
    # needs none of it (scipy.linalg is about 0.15 s of a command's start-up)
    from scipy.linalg.lapack import dgesv

    _, _, x, info = dgesv(a, b)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


def _symmetric_eigenvalues3(s: list) -> tuple[float, float, float]:
    """Eigenvalues of a symmetric 3x3 matrix (trigonometric solution of its characteristic
    cubic)."""
    (a, d, e), (_, b, f), (_, _, c) = s
    return symmetric_eigenvalues3(a, d, e, b, f, c)


def symmetric_eigenvalues3(a: float, d: float, e: float, b: float, f: float,
                           c: float) -> tuple[float, float, float]:
    """(largest, middle, smallest) eigenvalue of [[a, d, e], [d, b, f], [e, f, c]]."""
    p1 = d * d + e * e + f * f
    mean = (a + b + c) / 3.0
    p2 = (a - mean) ** 2 + (b - mean) ** 2 + (c - mean) ** 2 + 2.0 * p1
    if p2 == 0.0:
        return mean, mean, mean
    p = math.sqrt(p2 / 6.0)
    b00, b11, b22 = (a - mean) / p, (b - mean) / p, (c - mean) / p
    bd, be, bf = d / p, e / p, f / p
    half_det = (b00 * (b11 * b22 - bf * bf) - bd * (bd * b22 - bf * be)
                + be * (bd * bf - b11 * be)) / 2.0
    phi = math.acos(min(1.0, max(-1.0, half_det))) / 3.0
    largest = mean + 2.0 * p * math.cos(phi)
    smallest = mean + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return largest, 3.0 * mean - largest - smallest, smallest


def sqrtm_spd(s: np.ndarray) -> np.ndarray:
    """Square root of a symmetric positive definite matrix.

    For 3x3, from its eigenvalues alone by Cayley-Hamilton (Franca, 1989):
    sqrt(S) = (sigma1 sigma3 I + (sigma1^2 - sigma2) S - S^2) / (sigma1 sigma2 - sigma3),
    with sigma_k the elementary symmetric functions of sqrt(lambda_i).
    """
    n = s.shape[0]
    if n == 1:
        return np.sqrt(s)
    if n != 3:
        k, w = np.linalg.eigh(s)
        return (w * np.sqrt(k)) @ w.T
    r1, r2, r3 = (math.sqrt(max(v, 0.0)) for v in _symmetric_eigenvalues3(s.tolist()))
    sigma1, sigma2, sigma3 = r1 + r2 + r3, r1 * r2 + r1 * r3 + r2 * r3, r1 * r2 * r3
    return (sigma1 * sigma3 * np.eye(3) + (sigma1 * sigma1 - sigma2) * s - s @ s) / (
        sigma1 * sigma2 - sigma3)


def cholesky(a: np.ndarray) -> np.ndarray:
    """Lower-triangular L with L L^T = a, for a symmetric positive definite ``a``."""
    if a.shape[0] != 3:
        return np.linalg.cholesky(a)
    (a00, a01, a02), (_, a11, a12), (_, _, a22) = a.tolist()
    l00 = math.sqrt(a00)
    l10, l20 = a01 / l00, a02 / l00
    l11 = math.sqrt(a11 - l10 * l10)
    l21 = (a12 - l20 * l10) / l11
    l22 = math.sqrt(a22 - l20 * l20 - l21 * l21)
    return np.array([[l00, 0.0, 0.0], [l10, l11, 0.0], [l20, l21, l22]])


def double_diagonalization_damping(mass: np.ndarray, p: np.ndarray, ratio: float) -> np.ndarray:
    """D of the double diagonalization design: M = Q^T Q, P = Q^T K0 Q, D = Q^T 2 zeta K0^1/2 Q.

    With M = L L^T and S = L^-1 P L^-T = W K0 W^T (Q = W^T L^T): D = 2 zeta L S^1/2 L^T.
    ``mass`` (n, n) symmetric positive definite, ``p`` (n, n) symmetric positive
    (semi)definite; returns D (n, n). For n = 1 it is D = 2 zeta sqrt(M P).
    """
    chol = cholesky(mass)
    chol_inv = inv(chol)
    return 2.0 * ratio * chol @ sqrtm_spd(chol_inv @ p @ chol_inv.T) @ chol.T
