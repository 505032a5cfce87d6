"""The admittance controller as it runs on a robot: the reference implementation.

Every ``sample_time`` T, ``step(wrench)`` takes the base sensor's reading F_b and returns the
joint set-point q_d that the (continuous) joint PD (25) holds until the next step:

1. low-pass: ``filter_order`` first-order sections s <- a s + (1 - a) u, a = exp(-2 pi f_c T)
   (critically damped for order 2), started at the first reading;
2. transport delay: the value used is the filtered reading of ``delay`` steps earlier;
3. admittance: x_d'' of (24) or (28) at the current (x_d, x_d', q_d, q_d') with that wrench,
   exactly as the continuous loop writes it (CartesianLoop.admittance);
4. one exact step of the admittance's linear part: with e = x_d - x_0, Lambda_0, K_s, D_d at
   rest and u = Lambda_0 x_d'' + D_d x_d' + K_s e held over the step,
   (e, x_d') <- Phi (e, x_d') + Gamma u, the zero-order-hold discretization of
   Lambda_0 e'' + D_d e' + K_s e = u. For the 1-DOF loop this is the exact discretization of
   (13) or (18); elsewhere it is exact in the linear part and first order in the rest;
5. q_d = f^-1(x_d), q_d' = J^-1(q_d) x_d' (CartesianLoop.setpoints).

The simulation runs this class; users can embed it or port it line by line.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from fts_analysis.case.sections import Implementation
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.numerics.flow import zero_order_hold


def admittance_matrices(inertia: np.ndarray, damping: np.ndarray, stiffness: np.ndarray):
    """(A, B) of Lambda_0 e'' + D_d e' + K_s e = u, state (e, e'), shape (2m, 2m), (2m, m)."""
    m = inertia.shape[0]
    inverse = np.linalg.inv(inertia)
    a = np.zeros((2 * m, 2 * m))
    a[:m, m:] = np.eye(m)
    a[m:, :m], a[m:, m:] = -inverse @ stiffness, -inverse @ damping
    return a, np.vstack([np.zeros((m, m)), inverse])


def filter_pole(implementation: Implementation) -> float | None:
    """a = exp(-2 pi f_c T) of each first-order section; None without a filter."""
    if implementation.filter_cutoff is None:
        return None
    return math.exp(-2.0 * math.pi * implementation.filter_cutoff * implementation.sample_time)


class AdmittanceController:
    """Sampled-data admittance (24)/(28) with filter and delay; see the module docstring.

    Parameters
    ----------
    loop : CartesianLoop
        Gives the model, the impedance, the variant and x_0 = f(q0).
    implementation : Implementation
        sample_time, filter_cutoff, filter_order, delay.

    Attributes after each step: ``q_d``, ``dq_d`` (n,), ``x_d``, ``dx_d`` (m,).
    """

    def __init__(self, loop: CartesianLoop, implementation: Implementation) -> None:
        self.loop = loop
        self.implementation = implementation
        blocks = loop.rest_blocks()
        a, b = admittance_matrices(blocks.inertia, blocks.damping, blocks.stiffness)
        phi, gamma = zero_order_hold(a, b, implementation.sample_time)
        # (e, x_d')+ = Phi (e, x_d') + Gamma (Lambda_0 x_d'' + [K_s D_d] (e, x_d')), folded
        state_map = phi + gamma @ np.hstack([blocks.stiffness, blocks.damping])
        # one product per step: (e, x_d')+ = [state map | Gamma Lambda_0] (e, x_d', x_d'')
        self._step_map = np.hstack([state_map, gamma @ blocks.inertia])
        self._pole = filter_pole(implementation)
        self.reset()

    def reset(self) -> None:
        """Back to rest at x_0 (the filter and delay line start at the next reading)."""
        loop = self.loop
        self.x_d, self.dx_d = loop.x0.copy(), np.zeros(loop.m)
        self.q_d, self.dq_d = loop.q0.copy(), np.zeros(loop.n)
        self._sections: list[np.ndarray] | None = None
        self._line: deque | None = None

    def _filtered(self, wrench: np.ndarray) -> np.ndarray:
        if self._pole is None:
            return wrench
        if self._sections is None:
            self._sections = [wrench.copy() for _ in range(self.implementation.filter_order)]
        value = wrench
        for section in self._sections:
            section *= self._pole
            section += (1.0 - self._pole) * value
            value = section
        return value.copy()

    def _delayed(self, wrench: np.ndarray) -> np.ndarray:
        delay = self.implementation.delay
        if delay == 0:
            return wrench
        if self._line is None:
            self._line = deque([wrench] * delay, maxlen=delay)
        used = self._line[0]
        self._line.append(wrench)
        return used

    def step(self, wrench: np.ndarray, measured_q: np.ndarray | None = None) -> np.ndarray:
        """Take F_b (m,) measured now; return the joint set-point q_d (n,) for the next period.

        ``measured_q`` is accepted for drivers that pass it; (24) and (28) evaluate every term
        at q_d, so it does not enter the law.
        """
        del measured_q
        loop = self.loop
        used = self._delayed(self._filtered(np.asarray(wrench, dtype=float)))
        acceleration = loop.admittance(self.x_d, self.dx_d, self.q_d, self.dq_d, used)
        # ndarray.dot: on these sizes ``@`` costs about twice as much
        state = self._step_map.dot(np.concatenate((self.x_d - loop.x0, self.dx_d, acceleration)))
        m = loop.m
        self.x_d, self.dx_d = loop.x0 + state[:m], state[m:]
        self.q_d, self.dq_d = loop.setpoints(self.x_d, self.dx_d)
        return self.q_d
