"""The 1-DOF model of Section III (Fig. 2): a mass M driven by an actuator force F on a base sensor.

In the terms of the general model (Table I): q = x, M_c = M, J = J_b = 1, C_1 = 0, g_b = 0.
Sign convention as in (1): the sensor wrench F_b enters the base equation as -F_b.
It implements the robot-model interface with n = m = 1, so the general Cartesian loop runs on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.case.sections import ONE_DOF_TASK
from fts_analysis.models.base import Dynamics, Kinematics


@dataclass(frozen=True)
class MassOnSensor:
    """A single mass on a base force sensor.

    Parameters
    ----------
    mass : float
        M [kg], > 0.
    """

    kind = "one-dof"
    mass: float
    n_joints = 1
    task_dim = 1
    axes = ONE_DOF_TASK

    def forward_dynamics(self, force: float, f_ext: float) -> float:
        """Acceleration from (8): M x'' = F + F_ext."""
        return (force + f_ext) / self.mass

    def base_wrench(self, ddx: float, f_ext: float) -> float:
        """Base force from (9): F_b = F_ext - M x'' (valid for any motion, not only (8))."""
        return f_ext - self.mass * ddx

    def terms(self, q: np.ndarray, dq: np.ndarray) -> tuple[Kinematics, Dynamics]:
        """x = q, J = J_b = 1, J' q' = 0; M = M_c = M, C q' = C_1 q' = g = g_b = 0 (Table I)."""
        one, zero, m = np.ones((1, 1)), np.zeros(1), np.full((1, 1), self.mass)
        return (Kinematics(np.array(q, float).reshape(1), one, one, zero),
                Dynamics(m, m, zero, zero, zero, zero))

    def kinematics(self, q: np.ndarray, dq: np.ndarray | None = None) -> Kinematics:
        return self.terms(q, np.zeros(1))[0]

    def dynamics(self, q: np.ndarray, dq: np.ndarray) -> Dynamics:
        return self.terms(q, dq)[1]

    def base_gravity_jacobian(self, q) -> np.ndarray:
        """g_b = 0 (Table I)."""
        return np.zeros((1, 1))

    def external_torques(self, q, f_ext, contact=None) -> tuple[np.ndarray, np.ndarray]:
        """tau_ext,b = tau_ext,m = F_ext (Table I)."""
        f = np.array(f_ext, float).reshape(1)
        return f, f.copy()

    def inverse_kinematics(self, x, q_guess=None, elbow: str = "up") -> np.ndarray:
        return np.array(x, float).reshape(1)
