"""The set-point map q_d(x_d) of a redundant arm (n joints > m task coordinates).

Section IV assumes n = m, so q_d = f^-1(x_d). With n > m the task leaves an (n - m)-dimensional
null space, and the map needs a null-space task. Ours is a posture spring toward q0: with
K_n (n, n) the posture stiffness (``[nullspace] stiffness``, default M(q0)) and N_0 (n, n-m) an
orthonormal basis of the null space of J(q0), q_d is the root near the last one of

    f(q_d) = x_d,      Z^T (q_d - q0) = 0,      Z = K_n N_0 (n, n-m),

i.e. the posture spring's torque K_n (q_d - q0) has no component in the null space of J(q0):
the spring is at rest along every self-motion direction (the first-order optimality of
min (q - q0)^T K_n (q - q0) under f(q) = x_d). The null-space coordinates Z^T q are fixed, as in
the extended Jacobian of Park, Chung & Youm (the paper's [21]), so the map is a function of x_d
alone and its velocities are integrable (the problem of [22] does not arise).

Differentiating, J_e q_d' = (x_d', 0) with the extended Jacobian J_e = [J; Z^T] (n, n), so
q_d' = J^# x_d' with J^# = J_e^-1 [I_m; 0] (n, m): J J^# = I_m and Z^T J^# = 0. At q0 this is
the K_n-weighted pseudo-inverse K_n^-1 J^T (J K_n^-1 J^T)^-1 (dynamically consistent for
K_n = M(q0)). J^# replaces J^-1 in the set-point velocity, in Lambda_c = M_c J^#, in mu_1 and
in (24)/(28); q_d'' = J^# (x_d'' - J' q_d') since Z is constant.
"""

from __future__ import annotations

import numpy as np

from fts_analysis.case.sections import PLANAR_TASK
from fts_analysis.models.base import setpoint_map_failure

TOLERANCE = 1e-12  # [m, rad]: residual of the task and null-space equations
MAX_ITERATIONS = 60
MAX_STEP = 0.5  # [rad]: a larger Newton step means a near-singular J_e; damp it instead


def nullspace_basis(jacobian: np.ndarray) -> np.ndarray:
    """An orthonormal basis N (n, n - m) of the null space of a full-rank J (m, n), from its SVD."""
    m = jacobian.shape[0]
    return np.linalg.svd(jacobian)[2][m:].T


class NullspaceSetpoint:
    """q_d(x_d) with the posture task Z^T (q_d - q0) = 0, and its generalized inverse J^#.

    Parameters
    ----------
    model : RobotModel with n_joints > task_dim
    q0 : ndarray (n,)
    stiffness : ndarray (n, n) or None
        Posture stiffness K_n (symmetric positive definite); None takes M(q0).

    Holds the last solution as a warm start (a cache: results do not depend on it beyond
    which root is found, and the root near q0 is the one every run starts from).
    """

    def __init__(self, model, q0: np.ndarray, stiffness: np.ndarray | None = None) -> None:
        self.model, self.q0 = model, np.asarray(q0, dtype=float)
        n, m = model.n_joints, model.task_dim
        kin = model.kinematics(self.q0)
        if stiffness is None:
            stiffness = model.dynamics(self.q0, np.zeros(n)).mass
        self.stiffness = np.asarray(stiffness, dtype=float)
        rows = (self.stiffness @ nullspace_basis(kin.jacobian)).T  # Z^T (n - m, n)
        self.posture_rows = rows / np.linalg.norm(rows, axis=1, keepdims=True)
        self._rhs = np.vstack([np.eye(m), np.zeros((n - m, m))])
        # (q_d, x_d, J^#(q_d)) at q0: where a search that the last root cannot start starts
        self.origin = (self.q0.copy(), kin.x.copy(), self.inverse(kin.jacobian))
        self._last = self.origin

    def extended_jacobian(self, jacobian: np.ndarray) -> np.ndarray:
        """J_e = [J; Z^T], shape (n, n)."""
        return np.vstack([jacobian, self.posture_rows])

    def inverse(self, jacobian: np.ndarray) -> np.ndarray:
        """J^# = J_e^-1 [I_m; 0], shape (n, m), for the Jacobian J (m, n) at some q."""
        return np.linalg.solve(self.extended_jacobian(jacobian), self._rhs)

    def residual(self, q: np.ndarray, x_d: np.ndarray, kin) -> np.ndarray:
        """(f(q) - x_d, Z^T (q - q0)), shape (n,); a planar phi error wrapped to (-pi, pi]."""
        error = kin.x - x_d
        if self.model.axes == PLANAR_TASK:  # phi is an angle: any turn of 2 pi reaches it
            error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
        return np.concatenate([error, self.posture_rows @ (q - self.q0)])

    def setpoints(self, x_d: np.ndarray, dx_d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q_d (n,), q_d' = J^#(q_d) x_d' (n,)), J^# from the solution itself."""
        q_d = self.solve(x_d)
        return q_d, self._last[2] @ dx_d

    def solve(self, x_d: np.ndarray) -> np.ndarray:
        """q_d (n,) for x_d (m,): Newton steps on J_e from the last root moved by J^# dx, and
        where they do not converge from there (a jump far from the last root: a run that
        diverged, then the rest state asked), from ``origin``'s.

        Raises ConfigurationError when neither converges (x_d out of reach, or J_e
        singular: a task singularity or an algorithmic one of the posture task).
        """
        starts = (self._last,) if self._last is self.origin else (self._last, self.origin)
        for start in starts:
            q = self._newton(x_d, start)
            if q is not None:
                return q
        raise setpoint_map_failure(x_d, MAX_ITERATIONS)

    def _newton(self, x_d: np.ndarray, start) -> np.ndarray | None:
        """The root from ``start`` = (q, x, J^#), kept as the last one, or None."""
        last_q, last_x, last_inverse = start
        q = last_q + last_inverse @ (x_d - last_x)
        for _ in range(MAX_ITERATIONS):
            kin = self.model.kinematics(q)
            residual = self.residual(q, x_d, kin)
            if np.abs(residual).max() < TOLERANCE:
                self._last = (q.copy(), np.asarray(x_d, dtype=float).copy(),
                              self.inverse(kin.jacobian))
                return q
            extended = self.extended_jacobian(kin.jacobian)
            try:
                step = np.linalg.solve(extended, residual)
            except np.linalg.LinAlgError:
                step = None
            if step is None or np.abs(step).max() > MAX_STEP:  # near a singularity: damp
                step = extended.T @ np.linalg.solve(extended @ extended.T
                                                    + 1e-4 * np.eye(q.size), residual)
            q = q - step
        return None
