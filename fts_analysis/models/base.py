"""The robot-model interface every closed loop is written against.

Conventions, as in the paper's (1)-(6):
- generalized coordinates (x_b, q): base-link pose x_b (held at x_b* by the sensor) and joints q;
- the sensor wrench F_b enters the base rows of (1) as -F_b, so F_b is the wrench the robot
  exerts on the sensor; at rest and without external force F_b = -g_b(q);
- (5): F_b = tau_ext,b - M_c(q) q'' - C_1(q, q') q' - g_b(q), valid for any motion q'';
- (4): M(q) q'' + C(q, q') q' + g(q) = tau + tau_ext,m.
Task and wrench sizes are generic: 3 for a planar model (f_x, f_y, m_z), 6 for a spatial one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from fts_analysis.case.sections import Contact
from fts_analysis.errors import ConfigurationError


@dataclass(frozen=True)
class Kinematics:
    """End-effector coordinates x = f(q) and the Jacobians of (2).

    x : (m,) pose; jacobian : (m, n) J = dx/dq; base_jacobian : (m, m) J_b = dx/dx_b;
    jdot_qdot : (m,) J'(q, q') q' (zero when the velocity was not given).
    """

    x: np.ndarray
    jacobian: np.ndarray
    base_jacobian: np.ndarray
    jdot_qdot: np.ndarray


@dataclass(frozen=True)
class Dynamics:
    """The partitioned floating-base terms of (1) at x_b = x_b*, base at rest.

    mass : (n, n) M; coupling : (m, n) M_c; bias : (n,) C q'; base_bias : (m,) C_1 q';
    gravity : (n,) g; base_gravity : (m,) g_b.
    """

    mass: np.ndarray
    coupling: np.ndarray
    bias: np.ndarray
    base_bias: np.ndarray
    gravity: np.ndarray
    base_gravity: np.ndarray


class RobotModel(Protocol):
    """What a closed loop needs from a robot; implementations hold no state."""

    kind: str  # "one-dof", "planar" or "urdf": the key of fast/'s registry of loop twins
    n_joints: int
    task_dim: int
    axes: tuple  # names of the task coordinates (case/sections.py TASKS), task_dim of them

    def terms(self, q: np.ndarray, dq: np.ndarray) -> tuple[Kinematics, Dynamics]: ...

    def kinematics(self, q: np.ndarray, dq: np.ndarray | None = None) -> Kinematics: ...

    def dynamics(self, q: np.ndarray, dq: np.ndarray) -> Dynamics: ...

    def base_gravity_jacobian(self, q: np.ndarray) -> np.ndarray: ...

    def external_torques(self, q: np.ndarray, f_ext: np.ndarray,
                         contact: Contact | None = None) -> tuple[np.ndarray, np.ndarray]: ...

    def inverse_kinematics(self, x: np.ndarray, q_guess: np.ndarray | None = None,
                           elbow: str = "up") -> np.ndarray: ...


def setpoint_map_failure(x_d: np.ndarray, iterations: int) -> ConfigurationError:
    """The error of a redundant arm's set-point map (loops/setpoint.py, and its twin in
    fast/urdf.py) that found no root for x_d within ``iterations`` Newton steps."""
    return ConfigurationError(
        f"the redundant set-point map did not converge for x_d = {np.round(x_d, 6).tolist()} "
        f"within {iterations} steps (out of reach, or through a singularity of J or of the "
        "posture task)")


def tip_torques(kin: Kinematics, f_ext: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(tau_ext,b, tau_ext,m) of (2) for a wrench at the end effector: (J_b^T F, J^T F)."""
    return kin.base_jacobian.T @ f_ext, kin.jacobian.T @ f_ext


def base_wrench_from_terms(dyn: Dynamics, ddq: np.ndarray, tau_ext_b: np.ndarray) -> np.ndarray:
    """F_b of (5): tau_ext,b - M_c q'' - C_1 q' - g_b; shape (m,)."""
    return tau_ext_b - dyn.coupling @ ddq - dyn.base_bias - dyn.base_gravity


def forward_dynamics_from_terms(dyn: Dynamics, tau: np.ndarray,
                                tau_ext_m: np.ndarray) -> np.ndarray:
    """q'' of (4): M^-1 (tau + tau_ext,m - C q' - g); shape (n,)."""
    return np.linalg.solve(dyn.mass, tau + tau_ext_m - dyn.bias - dyn.gravity)
