"""The verdict's body-contact scan: the environment margin at every point of the contact map
(analysis/contacts.py), fast enough to run in every ``check``.

A massless spring k n n^T at a point changes the continuous loop's matrix by a rank-one term,
A(k) = A - k (B n)(n^T C_p) (B: the point's force input, C_p: its displacement), so an
eigenvalue reaches the imaginary axis at s = i w exactly where k g_n(i w) = 1 with g_n(s) =
-n^T C_p (s - A)^-1 B n real: on the real axis at k = 1 / g_n(0), and at every frequency where
Im g_n(i w) changes sign, k = 1 / Re g_n(i w). The first crossing from a stable A is a loss of
stability, so the margin along n is the smallest such k > 0. One eigendecomposition of A serves
every direction (g_n is a sum over A's modes), on a log grid of frequencies from 1e-3 of the
slowest mode to 1e3 of the fastest (or of the spring's own frequency at the cap), each sign
change refined by bisection. The fine fan of directions (FAST_DIRECTIONS) is scanned at once.

The route ranks the points; the softest point, and every point whose margin lies within
EXACT_BAND of the required stiffness, then get the map's own scan (contacts.point_margin), so
the warning quotes what ``contacts`` prints and a point is counted below the requirement only
as ``contacts`` counts it. A sampled loop (``[implementation]``) has no such structure between
samples: every point gets the map's scan.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from fts_analysis.analysis.contacts import contact_points, point_margin
from fts_analysis.analysis.environment import MARGIN_CAP, directions
from fts_analysis.analysis.ports import contact_label
from fts_analysis.loops.environment import port_rows, translation_rows

FAST_DIRECTIONS = {2: 90, 3: 90}  # half circle (2 degrees), half sphere (by translation dim.)
GRID = 800  # frequencies of the fast route (100 a decade over 8)
EXACT_BAND = 1.3  # points with a fast margin within this factor of the requirement: exact
BISECTIONS = 30  # per sign change of Im g (relative frequency resolution 1e-9 of the cell)


@dataclass(frozen=True)
class BodyMargins:
    """The environment margin at every point of the map (labels in the map's order), for the
    verdict's body-contact scan; ``margins[i]`` None: no spring up to ``cap`` destabilizes.
    ``exact[i]``: the margin is the map's own scan (else the fast route's)."""

    labels: tuple
    margins: tuple
    directions: tuple
    cap: float
    exact: tuple = ()

    def softest(self) -> int | None:
        """The index of the point with the smallest margin (None: no point has one)."""
        found = [i for i, m in enumerate(self.margins) if m is not None]
        return min(found, key=lambda i: self.margins[i]) if found else None


def _modal_gains(a: np.ndarray, b: np.ndarray, c_p: np.ndarray, dirs: np.ndarray):
    """(eigenvalues, residues (d, N)): g_n(s) = sum_i r_ni / (s - lambda_i) per direction."""
    lam, vectors = np.linalg.eig(a)
    inputs = np.linalg.solve(vectors, b @ dirs.T)  # (N, d): V^-1 B n
    outputs = dirs @ (c_p @ vectors)  # (d, N): n^T C_p V
    return lam, -(outputs * inputs.T)


def _gain(lam, residues, omega):
    """g_n(i w) for every direction (rows) and frequency (columns): one matrix product."""
    return residues @ (1.0 / (1j * omega[:, None] - lam)).T


def fast_margins(a: np.ndarray, b: np.ndarray, c_p: np.ndarray, dirs: np.ndarray,
                 cap: float = MARGIN_CAP) -> np.ndarray:
    """The smallest destabilizing k per direction (rows of ``dirs``, in the m-wrench's
    coordinates); inf where none up to ``cap``."""
    lam, residues = _modal_gains(a, b, c_p, dirs)
    magnitude = np.abs(lam)
    spring = np.sqrt(cap * np.abs(c_p @ b).max())  # a spring's own frequency at the cap
    top = 1e3 * max(magnitude.max(), spring)
    low = 1e-3 * max(magnitude[magnitude > 0].min() if np.any(magnitude > 0) else 1.0, 1e-9)
    omega = np.geomspace(low, top, GRID)
    g = _gain(lam, residues, omega)
    k = np.full(dirs.shape[0], np.inf)
    static = _gain(lam, residues, np.zeros(1))[:, 0].real
    k = np.where(static > 1.0 / cap, 1.0 / np.where(static > 0, static, 1.0), k)
    rows, cells = np.nonzero(np.signbit(g.imag[:, :-1]) != np.signbit(g.imag[:, 1:]))
    if rows.size:
        left, right = omega[cells], omega[cells + 1]
        sign_left = np.signbit(g.imag[rows, cells])
        for _ in range(BISECTIONS):
            middle = np.sqrt(left * right)
            value = (residues[rows] / (1j * middle[:, None] - lam)).sum(axis=-1)
            same = np.signbit(value.imag) == sign_left
            left, right = np.where(same, middle, left), np.where(same, right, middle)
        value = (residues[rows] / (1j * np.sqrt(left * right)[:, None] - lam)).sum(axis=-1)
        crossing = np.where(value.real > 1.0 / cap, 1.0 / np.where(value.real > 0,
                                                                     value.real, 1.0), np.inf)
        np.minimum.at(k, rows, crossing)
    return k


def _embedded(dirs: np.ndarray, axes: tuple) -> np.ndarray:
    """Translation directions (d, t) as rows of wrenches on the task ``axes``."""
    out = np.zeros((dirs.shape[0], len(axes)))
    out[:, translation_rows(axes)] = dirs
    return out


def body_margins(case, loop, count: int = 5, required: float | None = None) -> BodyMargins:
    """The margins of the map's points (``count`` per link or segment, plus the tip): the
    fast route ranks them, the map's scan settles the softest and those near ``required``."""
    contacts = contact_points(loop, count)
    labels = tuple("tip" if c is None else contact_label(c) for c in contacts)
    if case.implementation is not None:
        found = [point_margin(loop, c, case.implementation) for c in contacts]
        return BodyMargins(labels, tuple(m.stiffness for m in found),
                           tuple(m.direction for m in found), MARGIN_CAP,
                           (True,) * len(contacts))
    t = len(translation_rows(loop.axes))
    fan = directions(loop.axes, FAST_DIRECTIONS[t] if t > 1 else None)
    wrenches = _embedded(fan, loop.axes)
    margins, dirs, exact = [], [], []
    for contact in contacts:
        at = replace(loop, contact=contact)
        a, b = at.linearize_at_rest()
        per_direction = fast_margins(a, b, port_rows(at)[0], wrenches)
        j = int(np.argmin(per_direction))
        margins.append(None if not np.isfinite(per_direction[j]) else float(per_direction[j]))
        dirs.append(None if margins[-1] is None else fan[j].tolist())
        exact.append(False)
    softest = [i for i, m in enumerate(margins) if m is not None]
    check = set(sorted(softest, key=lambda i: margins[i])[:1])
    if required:
        check |= {i for i in softest if required / EXACT_BAND <= margins[i]
                  <= required * EXACT_BAND}
    for i in check:
        margin = point_margin(loop, contacts[i])
        margins[i], dirs[i], exact[i] = margin.stiffness, margin.direction, True
    return BodyMargins(labels, tuple(margins), tuple(dirs), MARGIN_CAP, tuple(exact))
