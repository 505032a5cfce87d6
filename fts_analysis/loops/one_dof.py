"""The 1-DOF loop of Fig. 3 as the general Cartesian loop with n = m = 1 (Table I).

With M_c = M, J = J_b = 1, C_1 = 0 and g_b = 0, (24) is (13) and (28) is (18); the first-order
solution of (27) is exact because the loop is linear. The general state (q, q', x_d, x_d') is
presented in the paper's order (x, x_d, x', x_d').
"""

from __future__ import annotations

import numpy as np

from fts_analysis.case.sections import Impedance, OneDofCase
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.plant import pd_scale, plant_model, plant_path
from fts_analysis.models.mass_on_sensor import MassOnSensor

STATE_NAMES = ("x", "x_d", "dx", "dx_d")
OUTPUT_NAMES = ("x", "dx")
PAPER_ORDER = [0, 2, 1, 3]  # (q, q', x_d, x_d') -> (x, x_d, x', x_d')


def one_dof_loop(case: OneDofCase) -> CartesianLoop:
    """The general closed loop on a mass on a base sensor."""
    imp, ctl = case.impedance, case.controller

    def as_matrix(value: float) -> np.ndarray:
        return np.full((1, 1), float(value))

    return CartesianLoop(
        model=MassOnSensor(case.mass),
        impedance=Impedance(as_matrix(imp.inertia), as_matrix(imp.damping),
                            as_matrix(imp.stiffness)),
        p=as_matrix(ctl.p),
        d=as_matrix(ctl.d),
        damping_ratio=0.0,
        q0=np.zeros(1),
        variant=case.variant,
        plant_model=plant_model(case),
        plant_path=plant_path(case),
        pd_scale=pd_scale(case),
    )


def is_defined(case: OneDofCase) -> bool:
    """False where (13)/(18) degenerates: M_d = M, or K_d = P for the compensated variant."""
    if case.impedance.inertia == case.mass:
        return False
    return case.variant == "basic" or case.impedance.stiffness != case.controller.p


def state_space_matrices(case: OneDofCase):
    """(A, B, C, D) in the paper's state order: z' = A z + B F_ext, outputs (x, x')."""
    a, b = one_dof_loop(case).linearize_at_rest()
    a = a[np.ix_(PAPER_ORDER, PAPER_ORDER)]
    c = np.zeros((2, 4))
    c[0, 0] = c[1, 2] = 1.0
    return a, b[PAPER_ORDER], c, np.zeros((2, 1))
