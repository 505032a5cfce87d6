"""Vectorised roots of many real quartics at once, for 1-DOF sweeps (batched eig is ~10x slower).

Ferrari's method: the resolvent cubic of a real quartic always has a real root m >= p/2, found
in real arithmetic; the quartic then splits into two real quadratics. One Newton step on the
original polynomial polishes every root.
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


def _sqrt_real(x: np.ndarray) -> np.ndarray:
    """Principal complex square root of real numbers."""
    return np.where(x >= 0, np.sqrt(np.abs(x)) + 0j, 1j * np.sqrt(np.abs(x)))


def quartic_roots(a4, a3, a2, a1, a0) -> np.ndarray:
    """All four complex roots of a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0, shape (N, 4).

    Every a4 must be non-zero.
    """
    a4, a3, a2, a1, a0 = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (a4, a3, a2, a1, a0))
    b, c, d, e = a3 / a4, a2 / a4, a1 / a4, a0 / a4
    # depressed quartic y^4 + p y^2 + q y + r, with s = y - b/4
    p = c - 3.0 * b * b / 8.0
    q = d - b * c / 2.0 + b**3 / 8.0
    r = e - b * d / 4.0 + b * b * c / 16.0 - 3.0 * b**4 / 256.0
    # (y^2 + m)^2 = (2m - p) y^2 - q y + (m^2 - r) is a perfect square when
    # 8 m^3 - 4 p m^2 - 8 r m + 4 p r - q^2 = 0; its largest real root has 2 m - p >= 0
    m = _largest_real_cubic_root(-p / 2.0, -r, p * r / 2.0 - q * q / 8.0)
    w = np.sqrt(np.maximum(2.0 * m - p, 0.0))
    safe_w = np.where(w > 1e-12 * (1.0 + np.abs(p)), w, 1.0)
    biquadratic = w <= 1e-12 * (1.0 + np.abs(p))  # q ~ 0: y^4 + p y^2 + r
    roots = []
    for sign in (1.0, -1.0):
        general = _sqrt_real(-(2.0 * m + p + sign * 2.0 * q / safe_w))
        roots.append((sign * w + general) / 2.0)
        roots.append((sign * w - general) / 2.0)
    y = np.stack(roots, axis=-1)
    if biquadratic.any():
        pb, rb = p[biquadratic], r[biquadratic]
        y_sq = [(-pb + sign * _sqrt_real(pb * pb - 4.0 * rb)) / 2.0 for sign in (1.0, -1.0)]
        y[biquadratic] = np.stack([np.sqrt(y_sq[0]), -np.sqrt(y_sq[0]), np.sqrt(y_sq[1]),
                                   -np.sqrt(y_sq[1])], axis=-1)
    s = y - (b / 4.0)[:, None]
    k4, k3, k2, k1, k0 = (x[:, None] for x in (a4, a3, a2, a1, a0))
    value = (((k4 * s + k3) * s + k2) * s + k1) * s + k0
    slope = ((4.0 * k4 * s + 3.0 * k3) * s + 2.0 * k2) * s + k1
    usable = np.abs(slope) > 1e-300
    return s - np.where(usable, value / np.where(usable, slope, 1.0), 0.0)
