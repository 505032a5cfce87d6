"""The continuous environment-margin scan decided from the spring's rank-one structure.

Along one direction the coupled matrix is A(k) = A_0 + k Delta (analysis/environment.py), and a
spring k n n^T changes it by a rank-one Delta = u v^T. The scan's test counts an eigenvalue
stable when Re lambda < -eps max(1, |lambda|) (analysis/linear.is_hurwitz, eps = 1e-9): its
boundary Gamma lies between the lines Re lambda = -eps and Re lambda = -eps Lambda, Lambda a
bound on |lambda| over the scan. An eigenvalue crosses the line Re lambda = -sigma at
-sigma + i w, w > 0, exactly where g(s) = v^T (s - A_0 - sigma)^-1 u is real at s = i w, i.e.
where g(s) - g(-s) = 0 at s = i w: the zeros of a single-input single-output system of state
matrix diag(S, -S), S = A_0 + sigma, one generalized eigenproblem, and there k = 1 / g(i w);
through -sigma itself at k = 1 / g(0). (Not the zeros of v^T (z - S^2)^-1 u at z = -w^2: S^2
squares ||A_0||, and with a stiff PD on light links, ||A_0|| = 3e7, a crossing near 1 rad/s
moved by 0.35 %, past BAND, and the margin came out low.) Between two consecutive crossings of
either line no eigenvalue enters or leaves the strip between them, so where the strip is empty
at one spring the test's answer is the same for every spring of that interval. The reference
test (eigenvalues of A_0 + k Delta) decides one spring per interval, every spring within BAND of
a crossing, and every spring of an interval whose strip is not empty.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.linalg.lapack import dggev

from fts_analysis.analysis.linear import STABILITY_TOLERANCE, hurwitz_rows

RANK_ONE = 1e-9  # Delta's second singular value against its first: rank one
BAND = 1e-3  # springs within this relative distance of a crossing: the reference test
REAL_ZERO = 1e-3  # a zero s with |Re s| <= REAL_ZERO |s| counts as imaginary (a candidate)
WIDEN = 1e-6  # the strip widened by WIDEN max(1, |lambda|) each side
MARKOV = 3  # terms of g's expansion at infinity in the bound on |lambda|


def locus_tests(free: np.ndarray, delta: np.ndarray,
                cap: float) -> Callable[[np.ndarray], np.ndarray] | None:
    """A batched test ``stable(ks) -> bools`` answering as is_hurwitz(eigvals(free + k delta))
    for 0 < k <= cap; None where delta is not rank one or a pencil is singular."""
    factors = _rank_one(delta) if np.isfinite(free).all() else None
    if factors is None:
        return None
    u, v = factors
    bound = _magnitude_bound(free, u, v, cap)
    if bound is None:
        return None
    lines = (STABILITY_TOLERANCE, STABILITY_TOLERANCE * bound)
    crossings = [_line_crossings(free, u, v, sigma) for sigma in lines]
    if any(c is None for c in crossings):
        return None
    edges = np.unique(np.concatenate(crossings))
    known: dict[int, bool | None] = {}  # interval -> its answer, None: the reference decides

    def stable(ks: np.ndarray) -> np.ndarray:
        ks = np.asarray(ks, dtype=float)
        interval = np.searchsorted(edges, ks)
        near = _near(ks, edges)
        answers = np.zeros(ks.size, dtype=bool)
        for i in np.nonzero(~near)[0]:  # one reference spring per new interval
            if interval[i] not in known:
                lam = np.linalg.eigvals(free + ks[i] * delta)
                known[interval[i]] = None if _in_strip(lam, lines) else bool(hurwitz_rows(lam))
        decided = ~near & np.array([known.get(i) is not None for i in interval], dtype=bool)
        answers[decided] = [known[i] for i in interval[decided]]
        if not decided.all():  # the reference test
            rest = ks[~decided]
            answers[~decided] = hurwitz_rows(np.linalg.eigvals(free + rest[:, None, None] * delta))
        return answers
    return stable


def _rank_one(delta: np.ndarray):
    """(u, v) with delta = u v^T to RANK_ONE of its largest entry, or None."""
    scale = np.abs(delta).max()
    if not (np.isfinite(scale) and scale > 0):
        return None
    column = int(np.argmax(np.abs(delta).max(axis=0)))
    row = int(np.argmax(np.abs(delta[:, column])))
    u, v = delta[:, column], delta[row] / delta[row, column]
    if np.abs(delta - np.outer(u, v)).max() > RANK_ONE * scale:
        return None
    return u, v


def _magnitude_bound(free, u, v, cap: float) -> float | None:
    """R >= |lambda| for every eigenvalue of free + k u v^T, 0 < k <= cap (and >= 1); None
    where no R up to 1.1^1000 times ||free||_F is found.

    Outside the disc of radius r = ||free||_F an eigenvalue lambda has 1 = k g(lambda) with
    g(lambda) = sum_j v^T free^j u / lambda^(j+1); |g| at |lambda| = R is at most the first
    MARKOV terms plus the tail |u| |v| r^J / (R^J (R - r)), which falls with R: the first R
    (in steps of 1.1) where cap times that bound is below 1 bounds every eigenvalue."""
    r = float(np.linalg.norm(free))
    markov, power = [], u
    for _ in range(MARKOV):
        markov.append(abs(float(v @ power)))
        power = free @ power
    tail = float(np.linalg.norm(u) * np.linalg.norm(v))
    radius = max(1.0, 1.1 * r)
    for _ in range(1000):
        bound = sum(m / radius ** (j + 1) for j, m in enumerate(markov))
        bound += tail * r ** MARKOV / (radius ** MARKOV * (radius - r))
        if cap * bound < 1.0:
            return radius
        radius *= 1.1
    return None


def _line_crossings(free, u, v, sigma: float) -> np.ndarray | None:
    """Every k > 0 where an eigenvalue of free + k u v^T is on Re lambda = -sigma (a superset:
    zeros near the real axis count too); None where the zeros' pencil is singular."""
    size = free.shape[0]
    shifted = free + sigma * np.eye(size)
    pencil = np.zeros((2 * size + 1, 2 * size + 1))  # g(s) - g(-s): diag(S, -S), [u; u], [v, v]
    pencil[:size, :size], pencil[size:2 * size, size:2 * size] = shifted, -shifted
    pencil[:size, -1] = pencil[size:2 * size, -1] = u
    pencil[-1, :size] = pencil[-1, size:2 * size] = v
    mass = np.eye(2 * size + 1)
    mass[-1, -1] = 0.0
    alpha_r, alpha_i, beta, *_, info = dggev(pencil, mass, compute_vl=0, compute_vr=0)
    alpha = alpha_r + 1j * alpha_i
    if info != 0 or np.any((np.abs(alpha) == 0) & (beta == 0)):
        return None
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    zeros = alpha[finite] / beta[finite]
    imaginary = (zeros.imag > 0) & (np.abs(zeros.real) <= REAL_ZERO * np.abs(zeros))
    frequencies = np.concatenate([[0.0], zeros.imag[imaginary]])
    try:  # g(i w) for every candidate frequency at once
        gains = np.linalg.solve(1j * frequencies[:, None, None] * np.eye(size) - shifted,
                                np.broadcast_to(u, (frequencies.size, size))[..., None])
    except np.linalg.LinAlgError:
        return None
    gains = gains[..., 0] @ v
    good = np.isfinite(gains) & (gains.real > 0)
    return 1.0 / gains.real[good]


def _near(ks: np.ndarray, edges: np.ndarray) -> np.ndarray:
    if edges.size == 0:
        return np.zeros(ks.size, dtype=bool)
    distance = np.abs(np.log(ks[:, None] / edges[None, :])).min(axis=1)
    return distance <= np.log1p(BAND)


def _in_strip(lam: np.ndarray, lines: tuple) -> bool:
    widen = WIDEN * np.maximum(1.0, np.abs(lam))
    return bool(np.any((lam.real >= -lines[1] - widen) & (lam.real <= -lines[0] + widen)))
