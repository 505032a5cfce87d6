"""Linear state-space tools shared by every loop: eigenvalues, stability, frequency grids,
passivity."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from fts_analysis.numerics.bounded_minimum import bounded_minimum

STABILITY_TOLERANCE = 1e-9  # real parts above -tol * max(1, |lambda|) count as not stable
PASSIVITY_TOLERANCE = 1e-6  # Hermitian eigenvalues above -tol * peak dissipation count as >= 0


def eigenvalues_of(matrix: np.ndarray) -> np.ndarray:
    """np.linalg.eigvals(matrix) (read-only), memoized on the matrix's exact bytes: an
    analysis asks for the same map's eigenvalues twice (a sampled map of a long delay line,
    200 states and 15 ms: its verdict, then its LinearModel's checks)."""
    matrix = np.ascontiguousarray(matrix, dtype=float)
    return _eigenvalues(matrix.tobytes(), matrix.shape)


@lru_cache(maxsize=8)
def _eigenvalues(data: bytes, shape: tuple) -> np.ndarray:
    values = np.linalg.eigvals(np.frombuffer(data, dtype=float).reshape(shape))
    values.setflags(write=False)
    return values


def is_hurwitz(eigenvalues: np.ndarray) -> bool:
    """All eigenvalues strictly in the open left half-plane (with a relative tolerance)."""
    return bool(hurwitz_rows(eigenvalues))


def hurwitz_rows(eigenvalues: np.ndarray) -> np.ndarray:
    """``is_hurwitz`` along the last axis: shape (..., k) -> bool array of shape (...)."""
    scale = np.maximum(1.0, np.abs(eigenvalues))
    return np.all(eigenvalues.real < -STABILITY_TOLERANCE * scale, axis=-1)


def frequency_grid(eigenvalues: np.ndarray, points: int = 400, decades: float = 2.0) -> np.ndarray:
    """Log-spaced angular frequencies [rad/s] spanning the poles' magnitudes, ``decades`` beyond."""
    mags = np.abs(eigenvalues[np.abs(eigenvalues) > 0])
    low = mags.min() if mags.size else 1.0
    high = mags.max() if mags.size else 1.0
    return np.logspace(np.log10(low) - decades, np.log10(high) + decades, points)


def frequency_response(a, b, c, d, omega: np.ndarray) -> np.ndarray:
    """G(j w) = C (j w I - A)^-1 B + D at every w.

    Returns
    -------
    ndarray, shape (len(omega), outputs, inputs), complex
    """
    n = a.shape[0]
    pencils = 1j * omega[:, None, None] * np.eye(n) - a
    return c @ np.linalg.solve(pencils, np.broadcast_to(b, (omega.size, *b.shape))) + d


@dataclass(frozen=True)
class PassivityTest:
    """Positive-real test of a square transfer matrix: min eig of (G + G^H)/2 over frequency."""

    passive: bool
    stable: bool
    min_hermitian_eig: float
    at_omega: float
    tolerance: float


def positive_real_test(a, b, c, d, eigenvalues: np.ndarray, refine: bool = True) -> PassivityTest:
    """Passivity test of a stable LTI system: min over w of eig (G(jw) + G(jw)^H)/2 >= -tol.

    The Hamiltonian matrix of Phi(s) = G(s) + G(-s)^T + 2 tol I has an eigenvalue j w exactly
    where det Phi(jw) = 0, so between consecutive |Im| parts of its eigenvalues the smallest
    Hermitian eigenvalue keeps its sign against -tol: evaluating G at those frequencies and
    between them decides the test without a frequency grid. ``refine`` then locates the worst
    frequency from the crossings at tol/1000 as well, a log grid and a bounded scalar
    search (for reports; sweeps skip it).

    The tolerance is PASSIVITY_TOLERANCE of the largest Hermitian eigenvalue at the poles'
    frequencies (the peak dissipation): the Cartesian loop loses passivity at very low
    frequency by a relative 1e-7 with gains L, from the O(1/P) skew part of its static
    stiffness, which this tolerance accepts and the check's numbers still show.
    """
    stable = is_hurwitz(eigenvalues)
    probes = np.abs(np.concatenate([eigenvalues, eigenvalues.imag]))
    probes = probes[probes > 0]
    response = modal_response(a, b, c, d)

    def hermitian_eigs(omega: np.ndarray) -> np.ndarray:
        g = response(np.atleast_1d(omega))
        return np.linalg.eigvalsh((g + np.conj(np.swapaxes(g, 1, 2))) / 2)

    at_probes = response(probes) if probes.size else np.zeros((0, *d.shape))
    gain = float(np.abs(at_probes).max()) if probes.size else 0.0
    peak = float(np.linalg.eigvalsh((at_probes + np.conj(np.swapaxes(at_probes, 1, 2))) / 2)
                 [:, -1].max()) if probes.size else 0.0
    tolerance = max(PASSIVITY_TOLERANCE * peak, 1e-12 * gain, 1e-300)
    levels = (tolerance, tolerance * 1e-3) if refine else (tolerance,)
    crossings = np.abs(np.concatenate(
        [np.linalg.eigvals(_hamiltonian(a, b, c, d, level)).imag for level in levels]))
    marks = np.unique(np.concatenate([probes, crossings[crossings > 0]]))
    if marks.size == 0:
        marks = np.ones(1)
    between = np.sqrt(marks[1:] * marks[:-1])
    points = np.concatenate([[0.0, marks[0] / 10.0], marks, between, [marks[-1] * 10.0]])
    if refine:
        points = np.concatenate([points, frequency_grid(eigenvalues, points=400, decades=3.0)])
    values = hermitian_eigs(points)[:, 0]
    i = int(np.argmin(values))
    worst, at = float(values[i]), float(points[i])
    if refine and at > 0:
        neighbours = np.sort(points)
        k = int(np.searchsorted(neighbours, at))
        lo = np.log10(neighbours[max(k - 1, 1)]) if k > 1 else np.log10(at) - 1.0
        hi = np.log10(neighbours[min(k + 1, neighbours.size - 1)])
        # scipy.optimize.minimize_scalar(method="bounded") without importing scipy.optimize
        best_x, best_fun = bounded_minimum(lambda s: hermitian_eigs(10.0**s)[0, 0], lo,
                                           max(hi, lo))
        if best_fun < worst:
            worst, at = float(best_fun), float(10.0**best_x)
    static = np.linalg.eigvalsh((d + d.T) / 2)[0] if d.size else 0.0
    worst = min(worst, float(static))
    return PassivityTest(stable and worst >= -tolerance, stable, worst, at, tolerance)


def modal_response(a, b, c, d) -> Callable[[np.ndarray], np.ndarray]:
    """omega -> G(j omega), shape (len(omega), outputs, inputs), from A's eigenvectors.

    One eigen-decomposition, then each frequency costs a scaling and a small product instead
    of an n x n solve. A nearly defective A (eigenvector condition above 1e8) falls back to
    ``frequency_response``.
    """
    lam, vectors = np.linalg.eig(a)
    if np.linalg.cond(vectors) > 1e8:
        return lambda omega: frequency_response(a, b, c, d, omega)
    left, right = c @ vectors, np.linalg.solve(vectors, b)

    def response(omega: np.ndarray) -> np.ndarray:
        scale = 1.0 / (1j * omega[:, None] - lam)
        return (left[None] * scale[:, None, :]) @ right + d

    return response


def _hamiltonian(a, b, c, d, tolerance: float) -> np.ndarray:
    """A - B_P R^-1 C_P of Phi(s) = G(s) + G(-s)^T + 2 tol I, realised on (A, -A^T)."""
    r_inv = np.linalg.inv(d + d.T + 2.0 * tolerance * np.eye(d.shape[0]))
    n = a.shape[0]
    b_r, c_r = b @ r_inv, c.T @ r_inv
    h = np.empty((2 * n, 2 * n))
    h[:n, :n] = a - b_r @ c
    h[:n, n:] = -b_r @ b.T
    h[n:, :n] = c_r @ c
    h[n:, n:] = -a.T + c_r @ b.T
    return h
