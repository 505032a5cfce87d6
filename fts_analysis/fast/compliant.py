"""The compliant sensor's plant (loops/compliant.py) on a UrdfArm, with the fewest array passes.

CompliantLoop.plant_response writes the arm with its base free through UrdfArm's
``floating_terms`` and ``external_torques``: the base map T (6 + n, k + n) applied to the
displacement, the velocity and, as T^T M T and T^T nle, to Pinocchio's full mass matrix and
bias; the tip load's J_b^T F and J^T F from a fresh kinematics pass, each mapped on its own
(about 190 us per call on paper-L's planar URDF, against about 40 us here). Here

  T^T (J^T w + (0, tau) - nle) = (tau_ext,b - C_1 v - g_b, tau + tau_ext,m - C v - g),

one product for all the generalized forces: the load's J^T w from one frame Jacobian at q with
the base at rest (w = T_task^T F, the task map of UrdfArm._kinematics_from_data), T^T M T in
two products, and the accelerations from one LAPACK solve.

Covered: a UrdfArm plant with the load at the tip (planar or spatial task); a contact runs
CompliantLoop's own code (``fused_plant`` returns None). tests/fast/test_compliant.py holds the
twin to CompliantLoop(..., fused_evaluation=False) to 1e-12.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgesv

from fts_analysis.fast.urdf import COVERED_TASKS
from fts_analysis.models.urdf_arm import PLANAR_ROWS, UrdfArm


def fused_plant(compliant) -> "FusedCompliantPlant | None":
    """The fused plant of a CompliantLoop, or None where it does not cover it."""
    arm = compliant.arm
    if (not isinstance(arm, UrdfArm) or arm.task not in COVERED_TASKS
            or compliant.loop.contact is not None):
        return None
    return FusedCompliantPlant(compliant)


class FusedCompliantPlant:
    """``plant_response`` of a CompliantLoop on a UrdfArm; see the module."""

    def __init__(self, compliant) -> None:
        import pinocchio as pin  # heavy (about 0.2 s); a UrdfArm has loaded it already

        arm = compliant.arm
        self.pin, self.arm, self.model = pin, arm, arm.model
        self.data = arm.model.createData()  # its own: the arm's workspace keeps its warm starts
        self.k, self.n = compliant.m, compliant.n
        self.map = arm.base_map()  # T (6 + n, k + n)
        self.map_t = np.ascontiguousarray(self.map.T)
        self.rows = np.ascontiguousarray(self.map[:6, :self.k])  # S (6, k): T's root block
        self.config = arm.workspace.config.copy()  # root placement; joints written per call
        self.velocity = np.zeros(arm.model.nv)
        self.twist = np.zeros(arm.model.nv)
        self.plate = compliant.plate_inertia
        self.stiffness, self.damping = compliant.stiffness, compliant.damping
        self.spatial = arm.task == "spatial"
        self.frame = pin.LOCAL_WORLD_ALIGNED

    def plant_response(self, base, q, dbase, dq, tau, f_ext):
        """(accelerations (k + n,), F_b (k,)) as CompliantLoop.plant_response."""
        pin, model, data = self.pin, self.model, self.data
        f_b = self.stiffness.dot(base) + self.damping.dot(dbase)
        self.config[7:] = q
        # the generalized forces in Pinocchio's coordinates: J^T T^T F of the load (base at
        # rest), the joint torque, less C v + g; T^T of them is (tau_ext,b, tau + tau_ext,m) - nle
        total = self._tip_torques(f_ext) if f_ext.any() else np.zeros(model.nv)
        total[6:] += tau
        self.twist[:6] = self.rows.dot(base)
        config = pin.integrate(model, self.config, self.twist)
        self.velocity[:6], self.velocity[6:] = self.rows.dot(dbase), dq
        mass = self.map_t.dot(pin.crba(model, data, config)).dot(self.map) + self.plate
        total -= pin.nonLinearEffects(model, data, config, self.velocity)
        generalized = self.map_t.dot(total)
        generalized[:self.k] -= f_b
        _, _, acceleration, info = dgesv(mass, generalized)
        if info > 0:
            raise np.linalg.LinAlgError("Singular matrix")
        return acceleration, f_b

    def _tip_torques(self, f_ext) -> np.ndarray:
        """J^T w (6 + n,) of the wrench at the tip, w its twist-frame form (T^T F of
        UrdfArm's task map): tau_ext,b and tau_ext,m of UrdfArm.external_torques once mapped
        by T^T."""
        arm, pin = self.arm, self.pin
        frame = pin.computeFrameJacobian(self.model, self.data, self.config, arm.end_effector,
                                         self.frame)
        wrench = np.zeros(6)
        if self.spatial:
            relative = self.data.oMf[arm.end_effector].rotation.dot(arm.rotation_ref_t)
            wrench[:3] = f_ext[:3]
            wrench[3:] = relative.dot(pin.Jlog3(relative).T.dot(f_ext[3:]))
        else:
            wrench[PLANAR_ROWS] = f_ext
        return frame.T.dot(wrench)
