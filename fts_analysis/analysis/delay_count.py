"""Stability of a sampled loop at any delay from its core alone, by the argument principle.

A transport delay of d samples appends m d copy states to the one-period map
(shift_reduction.py). Cut where the delay line feeds the loop, the map is a core
x+ = A x + B u, v = C x, with u the value v of d samples before (at d = 0: u = v); the
core's blocks are those of the map at one sample of delay, Phi_1 = [[A, B], [C, 0]]. The map
at delay d has the characteristic polynomial

    chi_d(z) = z^(m d) det(zI - A) det(I - z^-d H(z)),   H(z) = C (zI - A)^-1 B  (m x m),

so with every eigenvalue of A inside the circle |z| = r, all nc + m d roots of chi_d are inside
it exactly when f_d(z) = det(I - z^-d H(z)) does not wind about 0 along |z| = r (each root
outside winds it once backwards). f_d costs an m x m determinant per point instead of the
eigenvalues of the nc + m d states: H comes from one eigendecomposition of A, det(I - w H) is
a polynomial in w whose coefficients (from the traces of H's powers) serve every d.

The winding is summed over a grid of the upper half circle (f_d is real at z = +-r and
conjugate-symmetric), fine enough to follow z^-d (a quarter turn of it per step at most) and
H's poles (steps of about half the distance to the nearest eigenvalue of A), and subdivided
where two neighbouring values differ by more than RELATIVE_STEP of the first: so each step
turns the curve by less than 30 degrees. H is a sum of residues over A's eigenvalues, or, where
A's eigenvectors are ill-conditioned (e.g. equal filter sections: a Jordan block), a
back-substitution in A's Schur form. Undecided (None: the caller then takes the dense
eigenvalues) where the grid would need steps below MIN_STEP (a root of chi_d within about that
of the circle) or where an eigenvalue of A is not clearly inside the circle.

Only a count of 0 is a proof. A cluster of two (or an even number of) roots within less than
a grid step of the circle turns f_d by whole turns between two grid points, which the step
test cannot see; such a cluster always counts as roots outside (a stable map of two equal,
decoupled axes read unstable), so sampled.delay_test lets the eigenvalues decide "unstable".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import schur

RELATIVE_STEP = 0.5  # |f_{k+1} / f_k - 1| allowed between neighbouring grid points
MIN_STEP = 1e-7  # [rad] no finer grid: a root this close to the circle is left to eig
MAX_CONDITION = 1e6  # of A's eigenvectors for the residue form of H; beyond it, the Schur form
POLE_CLEARANCE = 1e-6  # eigenvalues of A within this (relative) of the circle: undecided
GRADING = 1.5  # ratio of the grid's steps away from a pole of H
MAX_PASSES = 24  # subdivisions of the grid before giving up (None)
SUBDIVISION = 4.0  # a coarse step is cut into about SUBDIVISION * change / RELATIVE_STEP pieces


@dataclass(frozen=True)
class DelayCore:
    """The core of a delay-augmented map (see the module docstring), ready for f_d.

    H(z) = left (zI - T)^-1 right with T diagonal (the eigenvalues: ``schur`` False) or A's
    complex Schur form. ``grids`` keeps each grid level's angles and det(I - w H)
    coefficients: they do not depend on the delay."""

    m: int
    radius: float
    poles: np.ndarray
    triangle: np.ndarray | None
    left: np.ndarray
    right: np.ndarray
    residues: np.ndarray | None = None  # (nc, m * m) with ``triangle`` None
    grids: dict = field(default_factory=dict, compare=False, repr=False)


def delay_core(phi_one: np.ndarray, m: int, radius: float) -> DelayCore | None:
    """The core of ``phi_one``, a map at one sample of delay whose last m states are the
    delay line; None where it is not one or an eigenvalue of A is not clearly inside."""
    nc = phi_one.shape[0] - m
    a, b, c = phi_one[:nc, :nc], phi_one[:nc, nc:], phi_one[nc:, :nc]
    if nc == 0 or phi_one[nc:, nc:].any():
        return None
    poles, vectors = np.linalg.eig(a)
    if np.abs(poles).max() >= radius * (1.0 - POLE_CLEARANCE):
        return None
    if np.linalg.cond(vectors) <= MAX_CONDITION:  # H(z) = sum_k residue_k / (z - pole_k)
        left, right = c @ vectors, np.linalg.solve(vectors, b.astype(complex))
        residues = np.einsum("ik,kj->kij", left, right).reshape(nc, m * m)
        return DelayCore(m, radius, poles, None, left, right, residues)

    triangle, unitary = schur(a, output="complex")
    return DelayCore(m, radius, np.diag(triangle).copy(), triangle, c @ unitary,
                     unitary.conj().T @ b)


def stable_at_delay(core: DelayCore, delay: int) -> bool | None:
    """Whether every eigenvalue of the map at ``delay`` (>= 1) samples is inside the circle
    of the core's radius; None where undecided."""
    theta, coefficients = _base_grid(core, delay)
    values = _horner(coefficients, core.radius * np.exp(1j * theta), delay)
    for _ in range(MAX_PASSES):
        ratio = values[1:] / values[:-1]
        change = np.abs(ratio - 1.0)
        coarse = np.flatnonzero(~(change <= RELATIVE_STEP))  # NaN counts as coarse
        if not coarse.size:
            half_turns = float(np.angle(ratio).sum()) / math.pi  # the whole circle's winding
            if abs(half_turns - round(half_turns)) > 1e-6:
                return None
            return round(half_turns) == 0
        pieces = np.clip(np.nan_to_num(SUBDIVISION * change[coarse] / RELATIVE_STEP, nan=32.0,
                                       posinf=32.0), 2, 32).astype(int)
        width = theta[coarse + 1] - theta[coarse]
        if (width / pieces).min() < MIN_STEP:
            return None
        where = np.repeat(coarse + 1, pieces - 1)  # pieces - 1 new angles in each
        rank = np.arange(where.size) - np.repeat(np.cumsum(pieces - 1) - (pieces - 1),
                                                 pieces - 1) + 1
        new = theta[where - 1] + (theta[where] - theta[where - 1]) * rank / np.repeat(
            pieces, pieces - 1)
        z = core.radius * np.exp(1j * new)
        theta = np.insert(theta, where, new)
        values = np.insert(values, where, _horner(_coefficients(core, z), z, delay))
    return None


def _base_grid(core: DelayCore, delay: int) -> tuple[np.ndarray, np.ndarray]:
    """The grid for delays up to 2^level - 1 >= ``delay`` and its coefficients (cached)."""
    level = max(3, math.ceil(math.log2(delay + 1)))
    if level not in core.grids:
        theta = _grid(core, 2 ** level - 1)
        core.grids[level] = theta, _coefficients(core, core.radius * np.exp(1j * theta))
    return core.grids[level]


def _grid(core: DelayCore, delay: int) -> np.ndarray:
    """Angles on [0, pi]: uniform steps of at most a quarter turn of z^-d, and steps growing
    by GRADING from half the distance of each pole of H to the circle."""
    step = math.pi / (4 * (delay + 1))
    parts = [np.linspace(0.0, math.pi, math.ceil(math.pi / step) + 1)]
    for pole in core.poles:
        gap = core.radius - abs(pole)
        count = max(1, math.ceil(math.log(max(step / gap, 1.0)) / math.log(GRADING)) + 1)
        offsets = 0.5 * gap * GRADING ** np.arange(count)
        angle = abs(float(np.angle(pole)))
        parts.extend([angle - offsets, [angle], angle + offsets])
    return np.unique(np.clip(np.concatenate(parts), 0.0, math.pi))


def _horner(coefficients: np.ndarray, z: np.ndarray, delay: int) -> np.ndarray:
    """f_d = sum_j c_j w^j, w = z^-d."""
    w = z ** -delay
    value = coefficients[:, -1]
    for k in range(coefficients.shape[1] - 2, -1, -1):
        value = value * w + coefficients[:, k]
    return value


def _coefficients(core: DelayCore, z: np.ndarray) -> np.ndarray:
    """(K, m + 1): det(I - w H(z_k)) = sum_j c[k, j] w^j."""
    m = core.m
    if core.triangle is None:  # one product: H's entries are residue sums
        h = (1.0 / (z[:, None] - core.poles[None, :])) @ core.residues
        return _det_coefficients(h.reshape(-1, m, m))
    t, nc = core.triangle, core.triangle.shape[0]
    x = np.empty((z.size, nc, m), dtype=complex)  # (zI - T) x = right by back-substitution
    for i in range(nc - 1, -1, -1):
        x[:, i] = ((core.right[i] + np.einsum("j,kjm->km", t[i, i + 1:], x[:, i + 1:]))
                   / (z - t[i, i])[:, None])
    return _det_coefficients(core.left @ x)


def _det_coefficients(h: np.ndarray) -> np.ndarray:
    """(K, m + 1): det(I - w H_k) = sum_j c[k, j] w^j, c_j = (-1)^j e_j, e_j the sum of
    H_k's principal minors of order j: written out up to m = 3, else from the power sums
    tr(H^i) (Newton's identities)."""
    m, ones = h.shape[-1], np.ones(h.shape[0], dtype=complex)
    if m <= 3:
        e = [ones, np.einsum("kii->k", h)]
        if m >= 2:
            e.append(sum(h[:, i, i] * h[:, j, j] - h[:, i, j] * h[:, j, i]
                         for i in range(m) for j in range(i + 1, m)))
        if m == 3:
            e.append(np.linalg.det(h))
        return np.stack([(-1) ** j * v for j, v in enumerate(e)], axis=1)
    sums, power = [], h
    for i in range(m):
        if i:
            power = power @ h
        sums.append(np.einsum("kii->k", power))
    elementary = [ones]
    for k in range(1, m + 1):
        total = sum((-1) ** (i - 1) * elementary[k - i] * sums[i - 1] for i in range(1, k + 1))
        elementary.append(total / k)
    return np.stack([(-1) ** j * e for j, e in enumerate(elementary)], axis=1)
