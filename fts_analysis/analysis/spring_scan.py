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

A long delay line (COUNTED_FROM states or more) is not decomposed whole: the maps are built at
one sample of delay (the core and one line block, 2 n + 2 m + filter + m states), and each is
decided at the case's delay by the winding count of analysis/delay_count.py, as the delay
scan does (sampled.delay_test): a count of 0 is a proof; an undecided count, or one that finds
roots outside a map smaller than sampled.TRUSTED_FROM states, goes to the reference test.
arm6 at 200 samples (1224 states): a few ms a spring instead of 3 s of eigenvalues.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np
from scipy.linalg import expm

from fts_analysis.analysis.delay_count import delay_core, stable_at_delay
from fts_analysis.analysis.sampled import (
    COUNTED_FROM,
    TRUSTED_FROM,
    UNIT_CIRCLE_TOLERANCE,
    discrete_size,
    discrete_system,
    period_parts,
)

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
        self.core_size = discrete_size(loop, implementation, held)
        self.delay = implementation.delay
        self.size = self.core_size + loop.m * self.delay
        self.counted = implementation.delay >= 1 and self.size >= COUNTED_FROM
        if self.counted:  # the maps at one sample of delay: the core of the count
            self.implementation = replace(implementation, delay=1)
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
            if self.counted:  # the core, the line's input and output blocks of the full map
                m, nc = self.loop.m, self.core_size
                check, mine = _core_blocks(check, nc, m), _core_blocks(mine, nc, m)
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
        if self.counted:
            return self._counted(ks, line, direction)
        radius = np.abs(np.linalg.eigvals(self._maps(ks, line))).max(axis=-1)
        edge = 1.0 - UNIT_CIRCLE_TOLERANCE
        answers = radius < edge
        for i in np.nonzero(~(np.abs(radius - edge) >= GUARD))[0]:  # near the edge, or NaN
            answers[i] = self.reference_stable(direction, float(ks[i]))
        return answers

    def _counted(self, ks: np.ndarray, line, direction) -> np.ndarray:
        """The winding count at the case's delay, from each spring's map at one sample."""
        answers = np.zeros(ks.size, dtype=bool)
        edge = 1.0 - UNIT_CIRCLE_TOLERANCE
        for i, phi_one in enumerate(self._maps(ks, line)):
            core = delay_core(phi_one, self.loop.m, edge) if np.isfinite(phi_one).all() else None
            counted = None if core is None else stable_at_delay(core, self.delay)
            if counted or (counted is False and self.size >= TRUSTED_FROM):
                answers[i] = bool(counted)
            else:
                answers[i] = self.reference_stable(direction, float(ks[i]))
        return answers


def _core_blocks(phi: np.ndarray, nc: int, m: int) -> np.ndarray:
    """The blocks a delay-augmented map (nc core states, then the line, newest first) shares
    with its map at one sample of delay: the core A, the oldest line block's column B and the
    newest's row C, as one (nc + m, nc + m) matrix [[A, B], [C, 0]]."""
    one = np.zeros((nc + m, nc + m))
    one[:nc, :nc], one[:nc, nc:] = phi[:nc, :nc], phi[:nc, -m:]
    one[nc:, :nc] = phi[nc:nc + m, :nc]
    return one
