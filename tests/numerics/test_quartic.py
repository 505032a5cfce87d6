"""The quartic solver's shortcuts against the plain formulas they replace, bit for bit; its
roots against np.roots are in test_sweep.py."""

import numpy as np

from fts_analysis.analysis.one_dof_batch import _functions
from fts_analysis.numerics import quartic


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.all((a.view(np.int64) == b.view(np.int64))
                                              | (np.isnan(a) & np.isnan(b))))


def one_dof_quartics(n: int, seed: int) -> np.ndarray:
    """Characteristic quartics of random 1-DOF designs, both variants (their resolvent cubics
    often have a near double root, where the discriminant is round-off)."""
    rng = np.random.default_rng(seed)
    m, m_d, d_d, k_d, p, d = 10.0 ** rng.uniform(-1, 3, size=(6, n))
    m_d = np.where(rng.uniform(size=n) < 0.3, m * rng.uniform(0.2, 1.0, n), m_d)
    preset = rng.uniform(size=n) < 0.5  # the one-dof preset's M, D_d, P, D, as in its sweeps
    m, d_d, p = np.where(preset, 1.0, m), np.where(preset, 31.3, d_d), np.where(preset, 5e3, p)
    d = np.where(preset, 1.4 * np.sqrt(p * m), d)
    basic = _functions("basic")["characteristic"](m, m_d, d_d, k_d, p, d)
    compensated = _functions("compensated")["characteristic"](m, m_d, d_d, k_d, p, d)
    return np.concatenate([np.array(basic), np.array(compensated)], axis=1)


def random_quartics(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    coefficients = 10.0 ** rng.uniform(-3, 6, size=(5, n))
    coefficients *= np.where(rng.uniform(size=(5, n)) < 0.3, -1.0, 1.0)
    coefficients[1:, ::17] = 0.0  # biquadratic and zero-root cases
    coefficients[2:, 5::19] *= -0.0
    return coefficients


def plain_cubic_root(b, c, d):
    """_largest_real_cubic_root as it was, with p**3 everywhere (the reference)."""
    p = c - b * b / 3.0
    q = 2.0 * (b * b * b) / 27.0 - b * c / 3.0 + d
    disc = q * q / 4.0 + p**3 / 27.0
    root_disc = np.sqrt(np.maximum(disc, 0.0))
    one_real = np.cbrt(-q / 2.0 + root_disc) + np.cbrt(-q / 2.0 - root_disc)
    scale = np.sqrt(np.maximum(-p / 3.0, 0.0))
    ratio = np.where(scale > 0, -q / (2.0 * np.where(scale > 0, scale, 1.0) ** 3), 0.0)
    three_real = 2.0 * scale * np.cos(np.arccos(np.clip(ratio, -1.0, 1.0)) / 3.0)
    return np.where(disc > 0, one_real, three_real) - b / 3.0


def resolvents(a4, a3, a2, a1, a0):
    """The resolvent cubics' (b, c, d) of the quartics, as Ferrari's split forms them."""
    shift = a3 / a4 / 4.0
    c, d, e = a2 / a4, a1 / a4, a0 / a4
    p = c - 6.0 * shift * shift
    square = shift * shift
    q = d - 2.0 * c * shift + 8.0 * (square * shift)
    r = e - d * shift + c * square - 3.0 * (square * square)
    return -p / 2.0, -r, p * r / 2.0 - q * q / 8.0


def test_the_cubic_root_is_bitwise_the_plain_formulas_one():
    rng = np.random.default_rng(3)
    cubics = [resolvents(*one_dof_quartics(20_000, 1)), resolvents(*random_quartics(20_000, 2)),
              tuple(rng.standard_normal((3, 20_000)) * 10.0 ** rng.uniform(-3, 3, (3, 20_000)))]
    u, v = rng.standard_normal((2, 20_000)) * 10.0 ** rng.uniform(-2, 2, (2, 20_000))
    cubics.append((-(2 * u + v), u * u + 2 * u * v, -u * u * v))  # double roots: disc ~ 0
    # a triple root at 2: p = q = 0 exactly; and double roots, where the discriminant is 0
    cubics.append((np.full(3, -6.0), np.full(3, 12.0), np.full(3, -8.0)))
    cubics.append((np.array([0.0, -3.0]), np.array([-3.0, 0.0]), np.array([2.0, 4.0])))
    branches, flips = np.zeros(2, int), 0
    with np.errstate(all="ignore"):
        for b, c, d in cubics:
            assert same_bits(quartic._largest_real_cubic_root(b, c, d), plain_cubic_root(b, c, d))
            p = c - b * b / 3.0
            q = 2.0 * (b * b * b) / 27.0 - b * c / 3.0 + d
            disc = q * q / 4.0 + p**3 / 27.0
            branches += np.sum(disc > 0), np.sum(disc < 0)
            flips += np.sum((disc > 0) != (q * q / 4.0 + p * p * p / 27.0 > 0))
    assert branches.min() > 10_000  # both branches of _discriminant are exercised, and cases
    assert flips > 100  # where p * p * p alone would give the discriminant's sign wrong


def test_the_rightmost_pick_is_bitwise_argmax_of_the_four_roots():
    for coefficients in (one_dof_quartics(20_000, 4), random_quartics(20_000, 5)):
        coefficients[2, ::23] = np.nan  # NaN roots: np.argmax picks the first NaN
        with np.errstate(all="ignore"):
            real, modulus = quartic.quartic_root_parts(*coefficients)
            re, mod, largest = quartic._rightmost_parts(*coefficients)
        pick = np.argmax(real, axis=-1)[:, None]
        assert same_bits(re, np.take_along_axis(real, pick, -1)[:, 0])
        assert same_bits(mod, np.take_along_axis(modulus, pick, -1)[:, 0])
        assert same_bits(largest, modulus.max(axis=-1))
