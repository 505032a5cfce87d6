"""The 1-DOF closed loop of Fig. 3: PD (7) on the mass (8), base force (9), admittance (13)/(18).

The loop is assembled from its parts rather than written as (14)-(15), so that the test
against the paper's closed form checks the assembly. States are offsets from x_0:
z = (x, x_d, x', x_d'); input F_ext; outputs x and x'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fts_analysis.case import Impedance, OneDofCase, PositionController
from fts_analysis.models.mass_on_sensor import MassOnSensor

STATE_NAMES = ("x", "x_d", "dx", "dx_d")
OUTPUT_NAMES = ("x", "dx")


def compensated_stiffness(stiffness: float, p: float) -> float:
    """Admittance stiffness of (18), K_d P / (P - K_d); infinite at K_d = P."""
    if stiffness == p:
        return math.inf
    return stiffness * p / (p - stiffness)


@dataclass(frozen=True)
class OneDofLoop:
    """The linear 1-DOF admittance loop.

    Parameters
    ----------
    model : MassOnSensor
    impedance : Impedance
        M_d, D_d, K_d of (11).
    controller : PositionController
        P, D of (7).
    admittance_stiffness : float
        K_d for (13), K_d P/(P - K_d) for (18).
    """

    model: MassOnSensor
    impedance: Impedance
    controller: PositionController
    admittance_stiffness: float

    @property
    def admittance_inertia(self) -> float:
        """M_d - M: the inertia the admittance (13) integrates with."""
        return self.impedance.inertia - self.model.mass

    @property
    def is_defined(self) -> bool:
        """False where (13)/(18) degenerates: M_d = M, or an infinite stiffness (K_d = P)."""
        return self.admittance_inertia != 0.0 and math.isfinite(self.admittance_stiffness)

    def rhs(self, t: float, z: np.ndarray, f_ext: float) -> np.ndarray:
        """Time derivative of z, shape (4,), under the external force ``f_ext``."""
        x, x_d, dx, dx_d = z
        c = self.controller
        force = -c.p * (x - x_d) - c.d * (dx - dx_d)  # (7)
        ddx = self.model.forward_dynamics(force, f_ext)  # (8)
        f_b = self.model.base_wrench(ddx, f_ext)  # (9)
        imp = self.impedance
        ddx_d = (f_b - imp.damping * dx_d - self.admittance_stiffness * x_d) / (
            self.admittance_inertia
        )  # (13) or (18)
        return np.array([dx, dx_d, ddx, ddx_d])

    def linearize(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) with z' = A z + B F_ext; exact, since the loop is linear.

        Returns
        -------
        A : ndarray, shape (4, 4)
        B : ndarray, shape (4, 1)
        """
        zero = np.zeros(4)
        b = self.rhs(0.0, zero, 1.0)
        a = np.column_stack([self.rhs(0.0, e, 0.0) for e in np.eye(4)])
        return a, b.reshape(4, 1)

    @staticmethod
    def output_matrices() -> tuple[np.ndarray, np.ndarray]:
        """(C, D) selecting the outputs x and x'; shapes (2, 4) and (2, 1)."""
        c = np.zeros((2, 4))
        c[0, 0] = 1.0
        c[1, 2] = 1.0
        return c, np.zeros((2, 1))


def one_dof_loop(case: OneDofCase) -> OneDofLoop:
    """The closed loop of a 1-DOF case, with the stiffness its admittance variant uses."""
    k = case.impedance.stiffness
    if case.variant == "compensated":
        k = compensated_stiffness(k, case.controller.p)
    return OneDofLoop(
        model=MassOnSensor(case.mass),
        impedance=case.impedance,
        controller=case.controller,
        admittance_stiffness=k,
    )
