"""Roots of many real quartics at once, in real arithmetic, for 1-DOF sweeps.

Ferrari's method: the resolvent cubic of a real quartic always has a real root m with
2m >= p, so the depressed quartic splits into two real quadratics. Each quadratic's roots
are returned as (real part, modulus), which is all a stability verdict needs, without complex
arithmetic (batched eig of companion matrices is ~10x slower).
"""

from __future__ import annotations

import numpy as np


def _discriminant(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """q^2/4 + p^3/27, exact (with p**3) where it is positive or near zero; elsewhere a value
    of the same (negative) sign, which is all the cubic reads there. NumPy's p**3 of a negative
    p is ~100 ns per entry (AVX-512 pow takes a slow path), p * p * p ~1 ns; the two differ by a
    few ulp, so the sign is trusted only 1e-14 of p^3/27 away from zero."""
    p, q = np.broadcast_arrays(p, q)
    cube = p * p * p / 27.0
    disc = q * q / 4.0 + cube
    exact = ~(disc < -1e-14 * np.abs(cube))  # also NaN
    if exact.any():
        p, q = p[exact], q[exact]
        disc[exact] = q * q / 4.0 + p**3 / 27.0
    return disc


def _largest_real_cubic_root(b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Largest real root of t^3 + b t^2 + c t + d = 0 (real coefficients), per entry."""
    p = c - b * b / 3.0
    q = 2.0 * (b * b * b) / 27.0 - b * c / 3.0 + d  # products: ** 3 is libm's pow, ~60 ns
    disc = _discriminant(p, q)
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


def _ferrari_split(a4, a3, a2, a1, a0):
    """(shift, the two quadratics' (beta, gamma)): the quartic's roots are y - shift over the
    roots y of y^2 + beta y + gamma."""
    b, c, d, e = a3 / a4, a2 / a4, a1 / a4, a0 / a4
    shift = b / 4.0
    # depressed quartic y^4 + p y^2 + q y + r, with s = y - b/4
    p = c - 6.0 * shift * shift
    square = shift * shift  # powers as products (** 3, ** 4: libm's pow, ~60 ns an entry)
    q = d - 2.0 * c * shift + 8.0 * (square * shift)
    r = e - d * shift + c * square - 3.0 * (square * square)
    # (y^2 + m)^2 = (2m - p) y^2 - q y + (m^2 - r) is a perfect square on the resolvent's root
    m = _largest_real_cubic_root(-p / 2.0, -r, p * r / 2.0 - q * q / 8.0)
    w = np.sqrt(np.maximum(2.0 * m - p, 0.0))
    # y^2 -+ w y + (m +- q / (2w)); w ~ 0 only where q ~ 0 (the biquadratic case)
    tiny = w <= 1e-9 * np.sqrt(np.abs(p) + np.sqrt(np.abs(r)) + 1e-300)
    half_q_w = np.where(tiny, 0.0, q / (2.0 * np.where(tiny, 1.0, w)))
    return shift, ((-w, m + half_q_w), (w, m - half_q_w))


def _roots_of_split(a4, a3, a2, a1, a0):
    """(real part, modulus) of each of the four roots, in quartic_root_parts' order."""
    shift, quadratics = _ferrari_split(a4, a3, a2, a1, a0)
    for beta, gamma in quadratics:
        re1, re2, imag = _quadratic_roots(beta, gamma)
        for re in (re1 - shift, re2 - shift):
            yield re, np.hypot(re, imag)


def quartic_root_parts(a4, a3, a2, a1, a0) -> tuple[np.ndarray, np.ndarray]:
    """Real parts and moduli of the four roots of a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0.

    Every a4 must be non-zero. Returns two arrays of shape (N, 4), matched root by root.
    """
    a4, a3, a2, a1, a0 = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (a4, a3, a2, a1, a0))
    real, modulus = zip(*_roots_of_split(a4, a3, a2, a1, a0))
    return np.stack(real, axis=-1), np.stack(modulus, axis=-1)


def quartic_roots(a4, a3, a2, a1, a0, steps: int = 2) -> np.ndarray:
    """The four complex roots of each quartic, shape (N, 4), roots 0, 1 and 2, 3 those of a
    real quadratic factor (a conjugate pair or two real roots): Ferrari's split, each root
    polished by Newton steps on the undepressed polynomial; quartics whose roots keep a
    residual above 1e-10 of the terms' size go to LAPACK's companion-matrix eigenvalues.
    A conjugate pair's second root is the conjugate of its polished first (Newton's steps,
    in real coefficients, keep the pair conjugate to the bit), so only a real pair's second
    root is polished on its own."""
    k4, k3, k2, k1, k0 = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (a4, a3, a2, a1, a0))
    shift, quadratics = _ferrari_split(k4, k3, k2, k1, k0)
    roots = []
    for beta, gamma in quadratics:
        re1, re2, imag = _quadratic_roots(beta, gamma)
        roots += [re1 - shift + 1j * imag, re2 - shift - 1j * imag]
    z = np.stack(np.broadcast_arrays(*roots), axis=-1)
    c4, c3, c2, c1, c0 = (k[..., None] for k in np.broadcast_arrays(k4, k3, k2, k1, k0))
    # complex copies made once: NumPy casts a real operand of a complex product the same way
    complex_c = tuple(c.astype(complex) for c in (c4, c3, c2, c1, c0))
    first = _newton(z[..., ::2], complex_c, steps)
    good = _is_root(first, (c4, c3, c2, c1, c0))  # a conjugate's residual is the same
    real = z[..., 1::2].imag == 0  # (N, 2): the pairs of real roots
    second = np.conj(first)
    if real.any():
        own = [np.broadcast_to(c, real.shape)[real] for c in (c4, c3, c2, c1, c0)]
        second[real] = _newton(z[..., 1::2][real], tuple(c.astype(complex) for c in own), steps)
        good[real] &= _is_root(second[real], own)
    z[..., ::2], z[..., 1::2] = first, second
    bad = ~np.all(good, axis=-1)
    if bad.any():
        companions = np.zeros((int(bad.sum()), 4, 4))
        companions[:, 0, :] = -np.concatenate([c3, c2, c1, c0], axis=-1)[bad] / c4[bad]
        companions[:, 1, 0] = companions[:, 2, 1] = companions[:, 3, 2] = 1.0
        z[bad] = np.sort_complex(np.linalg.eigvals(companions))  # a conjugate pair adjacent
    return z


def _rightmost_parts(a4, a3, a2, a1, a0):
    """(real part, modulus) of the root of largest real part (quartic_root_parts' first on
    ties, NaN first, as np.argmax picks), and the largest modulus; per entry, without the
    (N, 4) arrays."""
    roots = _roots_of_split(a4, a3, a2, a1, a0)
    best, best_modulus = next(roots)
    largest = best_modulus
    for re, modulus in roots:
        take = (re > best) | (np.isnan(re) & ~np.isnan(best))
        best = np.where(take, re, best)
        best_modulus = np.where(take, modulus, best_modulus)
        largest = np.maximum(largest, modulus)
    return best, best_modulus, largest


def rightmost_root(a4, a3, a2, a1, a0, steps: int = 3) -> np.ndarray:
    """The root of largest real part of each quartic, complex, of the coefficients'
    broadcast shape (at least 1-D).

    Ferrari's split loses accuracy when the roots spread over many decades and can then pick
    the wrong root, so the pick is polished by Newton steps on the undepressed polynomial and
    certified: its residual must be 1e-10 of the terms' size, and the quartic shifted right by
    the pick's real part plus 1e-7 of the largest root modulus must pass Routh-Hurwitz (no root
    further right). Quartics that fail go to LAPACK's balanced companion-matrix eigenvalues.
    """
    k4, k3, k2, k1, k0 = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (a4, a3, a2, a1, a0))
    re, mod, largest = _rightmost_parts(k4, k3, k2, k1, k0)
    z = re + 1j * np.sqrt(np.maximum(mod * mod - re * re, 0.0))
    # complex copies made once: NumPy casts a real operand of a complex product the same way
    c4, c3, c2, c1, c0 = (k.astype(complex) for k in (k4, k3, k2, k1, k0))
    z = _newton(z, (c4, c3, c2, c1, c0), steps)
    bad = ~_is_root(z, (c4, c3, c2, c1, c0))  # z is a root (also catches NaN) ...
    margin = 1e-7 * np.maximum(largest, 1e-300)
    bad |= ~routh_hurwitz(*shifted_quartic(k4, k3, k2, k1, k0, z.real + margin))  # ... rightmost
    if bad.any():
        k4, k3, k2, k1, k0 = np.broadcast_arrays(k4, k3, k2, k1, k0, z)[:5]
        companions = np.zeros((int(bad.sum()), 4, 4))
        companions[:, 0, :] = -np.stack([k3, k2, k1, k0], axis=-1)[bad] / k4[bad, None]
        companions[:, 1, 0] = companions[:, 2, 1] = companions[:, 3, 2] = 1.0
        roots = np.linalg.eigvals(companions)
        z[bad] = np.take_along_axis(roots, np.argmax(roots.real, axis=-1)[:, None], -1)[:, 0]
    return z


def _newton(z: np.ndarray, coefficients: tuple, steps: int) -> np.ndarray:
    """``steps`` Newton steps on c4 z^4 + ... + c0 from ``z`` (a root stays where the slope
    vanishes); the derivative's coefficients are formed once."""
    c4, c3, c2, c1, c0 = coefficients
    d4, d3, d2 = 4.0 * c4, 3.0 * c3, 2.0 * c2
    for _ in range(steps):
        value = (((c4 * z + c3) * z + c2) * z + c1) * z + c0
        slope = ((d4 * z + d3) * z + d2) * z + c1
        usable = slope != 0
        z = z - np.where(usable, value / np.where(usable, slope, 1.0), 0.0)
    return z


def _is_root(z: np.ndarray, coefficients: tuple, tolerance: float = 1e-10) -> np.ndarray:
    """Whether the quartic's residual at ``z`` is within ``tolerance`` of its terms' size
    (False for NaN)."""
    c4, c3, c2, c1, c0 = coefficients
    size_z = np.abs(z)
    size = (((np.abs(c4) * size_z + np.abs(c3)) * size_z + np.abs(c2)) * size_z
            + np.abs(c1)) * size_z + np.abs(c0)
    return np.abs((((c4 * z + c3) * z + c2) * z + c1) * z + c0) <= tolerance * size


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
