"""Roots of many real quartics at once, in real arithmetic, for 1-DOF sweeps.

Ferrari's method: the resolvent cubic of a real quartic always has a real root m with
2m >= p, so the depressed quartic splits into two real quadratics. Each quadratic's roots
are returned as (real part, modulus), which is all a stability verdict needs, without complex
arithmetic (batched eig of companion matrices is ~10x slower).
"""

from __future__ import annotations

import numpy as np


def _largest_real_cubic_root(b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Largest real root of t^3 + b t^2 + c t + d = 0 (real coefficients), per entry."""
    p = c - b * b / 3.0
    q = 2.0 * b**3 / 27.0 - b * c / 3.0 + d
    disc = q * q / 4.0 + p**3 / 27.0
    root_disc = np.sqrt(np.maximum(disc, 0.0))
    one_real = np.cbrt(-q / 2.0 + root_disc) + np.cbrt(-q / 2.0 - root_disc)
    scale = np.sqrt(np.maximum(-p / 3.0, 0.0))
    ratio = np.where(scale > 0, -q / (2.0 * np.where(scale > 0, scale, 1.0) ** 3), 0.0)
    three_real = 2.0 * scale * np.cos(np.arccos(np.clip(ratio, -1.0, 1.0)) / 3.0)
    return np.where(disc > 0, one_real, three_real) - b / 3.0


def _quadratic_roots(beta: np.ndarray, gamma: np.ndarray):
    """Roots of y^2 + beta y + gamma as (real part 1, real part 2, |imaginary part|)."""
    disc = beta * beta - 4.0 * gamma
    real = disc >= 0
    root = np.sqrt(np.abs(disc))
    big = -(beta + np.copysign(root, beta)) / 2.0  # the larger-magnitude real root: no cancellation
    small = np.where(big != 0, gamma / np.where(big != 0, big, 1.0), 0.0)
    return (np.where(real, big, -beta / 2.0), np.where(real, small, -beta / 2.0),
            np.where(real, 0.0, root / 2.0))


def quartic_root_parts(a4, a3, a2, a1, a0) -> tuple[np.ndarray, np.ndarray]:
    """Real parts and moduli of the four roots of a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0.

    Every a4 must be non-zero. Returns two arrays of shape (N, 4), matched root by root.
    """
    a4, a3, a2, a1, a0 = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (a4, a3, a2, a1, a0))
    b, c, d, e = a3 / a4, a2 / a4, a1 / a4, a0 / a4
    shift = b / 4.0
    # depressed quartic y^4 + p y^2 + q y + r, with s = y - b/4
    p = c - 6.0 * shift * shift
    q = d - 2.0 * c * shift + 8.0 * shift**3
    r = e - d * shift + c * shift * shift - 3.0 * shift**4
    # (y^2 + m)^2 = (2m - p) y^2 - q y + (m^2 - r) is a perfect square on the resolvent's root
    m = _largest_real_cubic_root(-p / 2.0, -r, p * r / 2.0 - q * q / 8.0)
    w = np.sqrt(np.maximum(2.0 * m - p, 0.0))
    # y^2 -+ w y + (m +- q / (2w)); w ~ 0 only where q ~ 0 (the biquadratic case)
    tiny = w <= 1e-9 * np.sqrt(np.abs(p) + np.sqrt(np.abs(r)) + 1e-300)
    half_q_w = np.where(tiny, 0.0, q / (2.0 * np.where(tiny, 1.0, w)))
    real, modulus = [], []
    for beta, gamma in ((-w, m + half_q_w), (w, m - half_q_w)):
        re1, re2, imag = _quadratic_roots(beta, gamma)
        for re in (re1, re2):
            real.append(re - shift)
            modulus.append(np.hypot(re - shift, imag))
    return np.stack(real, axis=-1), np.stack(modulus, axis=-1)


def rightmost_root(a4, a3, a2, a1, a0, steps: int = 3) -> np.ndarray:
    """The root of largest real part of each quartic, shape (N,), complex.

    Ferrari's split loses accuracy when the roots spread over many decades and can then pick
    the wrong root, so the pick is polished by Newton steps on the undepressed polynomial and
    certified: its residual must be 1e-10 of the terms' size, and the quartic shifted right by the pick's real part plus 1e-7 of the largest root
    modulus must pass Routh-Hurwitz (no root further right). Quartics that fail go to LAPACK's
    balanced companion-matrix eigenvalues.
    """
    k4, k3, k2, k1, k0 = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (a4, a3, a2, a1, a0))
    real, modulus = quartic_root_parts(k4, k3, k2, k1, k0)
    pick = np.argmax(real, axis=-1)[:, None]
    re = np.take_along_axis(real, pick, axis=-1)[:, 0]
    mod = np.take_along_axis(modulus, pick, axis=-1)[:, 0]
    z = re + 1j * np.sqrt(np.maximum(mod * mod - re * re, 0.0))
    for _ in range(steps):
        value = (((k4 * z + k3) * z + k2) * z + k1) * z + k0
        slope = ((4.0 * k4 * z + 3.0 * k3) * z + 2.0 * k2) * z + k1
        usable = slope != 0
        z = z - np.where(usable, value / np.where(usable, slope, 1.0), 0.0)
    margin = 1e-7 * np.maximum(modulus.max(axis=-1), 1e-300)
    size = (((np.abs(k4) * np.abs(z) + np.abs(k3)) * np.abs(z) + np.abs(k2)) * np.abs(z)
            + np.abs(k1)) * np.abs(z) + np.abs(k0)
    residual = np.abs((((k4 * z + k3) * z + k2) * z + k1) * z + k0)
    bad = ~(residual <= 1e-10 * size)  # z is a root (also catches NaN) ...
    bad |= ~routh_hurwitz(*shifted_quartic(k4, k3, k2, k1, k0, z.real + margin))  # ... rightmost
    if bad.any():
        companions = np.zeros((int(bad.sum()), 4, 4))
        companions[:, 0, :] = -np.stack([k3, k2, k1, k0], axis=-1)[bad] / k4[bad, None]
        companions[:, 1, 0] = companions[:, 2, 1] = companions[:, 3, 2] = 1.0
        roots = np.linalg.eigvals(companions)
        z[bad] = np.take_along_axis(roots, np.argmax(roots.real, axis=-1)[:, None], -1)[:, 0]
    return z


def shifted_quartic(a4, a3, a2, a1, a0, sigma):
    """Coefficients of p(t + sigma) for p(s) = a4 s^4 + ... + a0 (Taylor shift)."""
    b3 = a3 + 4.0 * a4 * sigma
    b2 = a2 + sigma * (3.0 * a3 + 6.0 * a4 * sigma)
    b1 = a1 + sigma * (2.0 * a2 + sigma * (3.0 * a3 + 4.0 * a4 * sigma))
    b0 = a0 + sigma * (a1 + sigma * (a2 + sigma * (a3 + a4 * sigma)))
    return a4, b3, b2, b1, b0


def routh_hurwitz(a4, a3, a2, a1, a0) -> np.ndarray:
    """Every root of the quartic in the open left half-plane (Routh-Hurwitz, sign-normalised)."""
    sign = np.sign(a4)
    a4, a3, a2, a1, a0 = (sign * np.asarray(c, dtype=float) for c in (a4, a3, a2, a1, a0))
    positive = (a4 > 0) & (a3 > 0) & (a2 > 0) & (a1 > 0) & (a0 > 0)
    return positive & (a3 * a2 > a4 * a1) & (a3 * a2 * a1 > a4 * a1 * a1 + a3 * a3 * a0)
