"""Batched stability tests of the sampled loop on the springs k n n^T of one direction.

The environment margin's scan (analysis/environment.py) asks "is the sampled loop stable on
the spring k n n^T?" for some 60 values of k per direction. A massless spring changes only
two of the loop's rest blocks, each by k times a fixed matrix (the joint accelerations and
the measured F_b: loops/environment.couple_blocks), so the one-period map is

    Phi(k) = R_0 + k R_1 + [phi_p(k) (dq, dq') + gamma_p(k) S(k); 0],

where R_0 + k R_1 is every row of the map but the plant's (discrete_system with the plant's
hold set to zero, affine in k), S(k) its admittance rows (the set-point s_{k+1} the plant's
hold carries over the period) and phi_p, gamma_p the plant's zero-order hold, one
``expm`` per k. All k of a chunk go through one batched ``expm`` and one batched ``eigvals``.
The decomposition is checked against discrete_system's own map at one spring of the first
direction (otherwise the reference test runs), and a spectral radius within GUARD of the unit
circle's tolerance is decided by the reference test itself, so every answer is the reference's.
Only the continuous PD is covered: a sampled PD holds its torque inside the period (the
reference test runs).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np
from scipy.linalg import expm

from fts_analysis.analysis.sampled import UNIT_CIRCLE_TOLERANCE, discrete_system, period_parts

GUARD = 1e-5  # radii this close to 1 - UNIT_CIRCLE_TOLERANCE go to the reference test (the
# batched and the reference maps' radii differ by up to 4e-8, at the stiffest springs)
CHECK_SPRING = 1e4  # [N/m] the spring at which the decomposition is checked
CHECK_TOLERANCE = 1e-9  # relative to the largest entry of the reference map


class SampledSpringLine:
    """Per direction, a batched test ``stable(ks) -> bools`` equal to the reference's.

    ``unit_rows(direction)``: the environment rows E (m, N) of the unit spring n n^T;
    ``reference_matrix(direction, k)``: the reference one-period map on k n n^T;
    ``reference_stable(direction, k)``: the reference test.
    """

    def __init__(self, loop, implementation, unit_rows: Callable, reference_matrix: Callable,
                 reference_stable: Callable) -> None:
        self.loop, self.implementation = loop, implementation
        self.unit_rows, self.reference_matrix = unit_rows, reference_matrix
        self.reference_stable = reference_stable
        self.blocks = loop.rest_blocks()
        held = period_parts(loop, implementation, self.blocks)
        zero = np.zeros_like
        self._no_plant = replace(held, phi_p=zero(held.phi_p), gamma_p=zero(held.gamma_p),
                                 gamma_f=zero(held.gamma_f))
        self._r0 = self._rows(self.blocks)
        self._checked: bool | None = None  # the decomposition against discrete_system

    def _rows(self, blocks) -> np.ndarray:
        parts = replace(self._no_plant, blocks=blocks)
        return discrete_system(self.loop, self.implementation, parts=parts)[0]

    def tests(self, direction: np.ndarray) -> Callable[[np.ndarray], np.ndarray] | None:
        """The batched test along ``direction``, or None where the decomposition fails."""
        rows = self.unit_rows(direction)
        d_ddq, d_wrench = self.blocks.ddq_f @ rows, self.blocks.base_wrench_f @ rows
        r1 = self._rows(self._blocks_at(1.0, d_ddq, d_wrench)) - self._r0
        line = (d_ddq, r1)
        if self._checked is None:  # the structure is the same for every direction: once
            check = self.reference_matrix(direction, CHECK_SPRING)
            mine = self._maps(np.array([CHECK_SPRING]), line)[0]
            self._checked = bool(np.abs(mine - check).max()
                                 <= CHECK_TOLERANCE * np.abs(check).max())
        if not self._checked:
            return None

        def stable(ks: np.ndarray) -> np.ndarray:
            return self._stable(np.asarray(ks, dtype=float), line, direction)
        return stable

    def _blocks_at(self, k: float, d_ddq: np.ndarray, d_wrench: np.ndarray):
        return replace(self.blocks, ddq=self.blocks.ddq - k * d_ddq,
                       base_wrench=self.blocks.base_wrench - k * d_wrench)

    def _maps(self, ks: np.ndarray, line) -> np.ndarray:
        """Phi(k) (len(ks), X, X) from the module docstring's decomposition."""
        d_ddq, r1 = line
        n, size = self.loop.n, self.blocks.ddq.shape[1]
        block = np.zeros((ks.size, size, size))  # the plant (dq, dq') driven by the set-point
        block[:, :n, n:2 * n] = np.eye(n)
        block[:, n:2 * n] = self.blocks.ddq - ks[:, None, None] * d_ddq
        held = expm(block * self.implementation.sample_time)
        phi = self._r0 + ks[:, None, None] * r1
        setpoint = phi[:, 2 * n:size]
        phi[:, :2 * n] += held[:, :2 * n, 2 * n:] @ setpoint
        phi[:, :2 * n, :2 * n] += held[:, :2 * n, :2 * n]
        return phi

    def _stable(self, ks: np.ndarray, line, direction) -> np.ndarray:
        radius = np.abs(np.linalg.eigvals(self._maps(ks, line))).max(axis=-1)
        edge = 1.0 - UNIT_CIRCLE_TOLERANCE
        answers = radius < edge
        for i in np.nonzero(~(np.abs(radius - edge) >= GUARD))[0]:  # near the edge, or NaN
            answers[i] = self.reference_stable(direction, float(ks[i]))
        return answers
