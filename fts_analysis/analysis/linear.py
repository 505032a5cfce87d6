"""Linear state-space tools shared by every loop: eigenvalues, stability, frequency grids, passivity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STABILITY_TOLERANCE = 1e-9  # real parts above -tol * max(1, |lambda|) count as not stable


def is_hurwitz(eigenvalues: np.ndarray) -> bool:
    """All eigenvalues strictly in the open left half-plane (with a relative tolerance)."""
    scale = np.maximum(1.0, np.abs(eigenvalues))
    return bool(np.all(eigenvalues.real < -STABILITY_TOLERANCE * scale))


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


def positive_real_test(a, b, c, d, eigenvalues: np.ndarray) -> PassivityTest:
    """Frequency-domain passivity test of a stable LTI system (Hermitian part >= 0 for all w).

    A dense log grid finds the worst frequency; a bounded scalar search refines it. The
    tolerance is relative to the largest gain seen, so lossless directions (Re G = 0) pass.
    """
    from scipy.optimize import minimize_scalar

    stable = is_hurwitz(eigenvalues)

    def hermitian_min(omega: np.ndarray) -> np.ndarray:
        g = frequency_response(a, b, c, d, np.atleast_1d(omega))
        return np.linalg.eigvalsh((g + np.conj(np.swapaxes(g, 1, 2))) / 2)[:, 0]

    grid = frequency_grid(eigenvalues, points=3000, decades=3.0)
    values = hermitian_min(grid)
    gain = np.abs(frequency_response(a, b, c, d, grid)).max()
    i = int(np.argmin(values))
    lo, hi = np.log10(grid[max(i - 1, 0)]), np.log10(grid[min(i + 1, grid.size - 1)])
    best = minimize_scalar(lambda s: hermitian_min(10.0**s)[0], bounds=(lo, hi), method="bounded")
    worst, at = (best.fun, 10.0**best.x) if best.fun < values[i] else (values[i], grid[i])
    static = np.linalg.eigvalsh((d + d.T) / 2)[0] if d.size else 0.0
    worst = min(float(worst), float(static))
    tolerance = 1e-9 * max(gain, 1e-300)
    return PassivityTest(stable and worst >= -tolerance, stable, worst, float(at), tolerance)
