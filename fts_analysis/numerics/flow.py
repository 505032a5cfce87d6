"""The linear flow: exp(A t) along a time grid, its blocked recurrence, the zero-order hold,
and the first-order form of a second-order system. Pure NumPy/SciPy; imports nothing of the
package.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def second_order_matrix(inertia, damping, stiffness) -> np.ndarray:
    """A (2 m, 2 m) of M x'' + D x' + K x = 0 in (x, x'): [[0, I], [-M^-1 K, -M^-1 D]]
    (the companion form; scalars or (m, m) arrays)."""
    inverse = np.linalg.inv(np.atleast_2d(inertia))
    m = inverse.shape[0]
    return np.block([[np.zeros((m, m)), np.eye(m)],
                     [-inverse @ np.atleast_2d(stiffness), -inverse @ np.atleast_2d(damping)]])


def zero_order_hold(a: np.ndarray, b: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Gamma) of z' = A z + B u with u held over ``period``: expm of [[A, B], [0, 0]] T."""
    n, k = b.shape
    block = np.zeros((n + k, n + k))
    block[:n, :n], block[:n, n:] = a, b
    full = expm(block * period)
    return full[:n, :n], full[:n, n:]


FLOW_BLOCK = 64  # samples advanced per matrix product in linear_flow's recurrence
GRID_TOLERANCE = 1e-9  # |t_k - (t_1 + k h)| / h below which times count as a uniform grid


def linear_flow(a: np.ndarray, start: np.ndarray, times: np.ndarray) -> np.ndarray:
    """exp(A t_k) start for every t_k >= 0: rows (N, n).

    Where the positive times form a uniform grid t_1 + k h (to GRID_TOLERANCE h, so the times
    used differ from the given ones by at most 1e-9 h), one expm(A t_1), one expm(A h) and the
    recurrence s_{k+1} = exp(A h) s_k give every sample, FLOW_BLOCK samples per product with
    the powers exp(A h)^j; round-off does not grow along a stable flow. Other times take one
    expm each.
    """
    out = np.tile(np.asarray(start, dtype=float), (times.size, 1))
    positive = np.flatnonzero(times > 0.0)
    t = times[positive]
    if t.size < 3:
        out[positive] = expm(a[None] * t[:, None, None]) @ start
        return out
    h = (t[-1] - t[0]) / (t.size - 1)
    if h <= 0.0 or np.max(np.abs(t - (t[0] + h * np.arange(t.size)))) > GRID_TOLERANCE * h:
        out[positive] = expm(a[None] * t[:, None, None]) @ start
        return out
    out[positive] = blocked_orbit(expm(a * h), expm(a * t[0]) @ start, t.size)
    return out


def blocked_orbit(step: np.ndarray, state: np.ndarray, count: int) -> np.ndarray:
    """step^k state for k = 0 .. count - 1, rows (count, n): the powers step^0 ... step^(B-1),
    B = min(FLOW_BLOCK, count), give a block of B states from its first by one product."""
    block = min(FLOW_BLOCK, count)
    powers = [np.eye(step.shape[0])]
    for _ in range(block - 1):
        powers.append(step @ powers[-1])
    powers = np.array(powers)  # (B, n, n)
    advance = step @ powers[-1]  # step^B
    rows = []
    for first in range(0, count, block):
        rows.append((powers @ state)[:min(block, count - first)])
        state = advance @ state
    return np.concatenate(rows)
