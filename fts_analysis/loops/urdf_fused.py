"""The Cartesian loop's three model-facing steps on a URDF arm, with the fewest Pinocchio passes.

CartesianLoop (loops/cartesian.py) writes the set-point map, the plant and the admittance once
for every robot model, through the model's ``kinematics``/``terms``; on a UrdfArm each of those
costs 25-60 us, mostly in building arrays Pinocchio has already computed. Here the same
equations run on the Pinocchio data directly:

- set-points: the inverse kinematics of UrdfArm (same predictor, iteration, tolerance and warm
  start ``arm._solved``), each iterate one kinematics pass; the converged pass leaves J(q_d),
  J_b(q_d), the rotation-vector map and the LU of J, and q_d' = J^-1 x_d' uses that LU;
- admittance (24)/(28) at (q_d, q_d'): one crba and one nonLinearEffects at q_d (only their
  base rows: M_c and C_1 q_d' + g_b, the sum the law needs) and the classical acceleration for
  J' q_d'; the kinematics come from the set-point map's last pass where it is the same q_d;
- plant (4) under (25) and F_b (5): one computeAllTerms and one gravity at (q, q'), the tip
  load's J^T F from the same pass, the double-diagonalization damping from one generalized
  symmetric eigenproblem P v = lambda M v (LAPACK dsygv): with V^T M V = I,
  D = 2 zeta (M V) diag(lambda^1/2) (M V)^T, the same D as M = Q^T Q, P = Q^T K0 Q.

Covered: a UrdfArm with n = m (spatial or planar task) as the controller's model and the plant
(no [plant]), the load at the tip or at a contact (the contact's torques through the model),
(24) and (28) with either solver of (27) (the exact one through CartesianLoop). Everything else
runs the general code (``fused_urdf`` returns None). CartesianLoop takes the fused methods
(rhs, setpoints, plant, admittance, measured_wrench) through UrdfArm.fused_loop, as it takes
the planar arm's (loops/planar3_fused.py). tests/test_urdf_fused.py holds every step to the
general route (``fused_evaluation=False``) to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg.lapack import dgesv, dgetrf, dgetrs, dsygv

from fts_analysis.errors import ConfigurationError
from fts_analysis.models.urdf_arm import (
    IK_MAX_ITERATIONS,
    IK_MAX_STEP,
    IK_TOLERANCE,
    UrdfArm,
    _inverse_left_jacobian_rate,
)

PLANAR_ROWS = [0, 1, 5]
TWO_PI = 2.0 * math.pi


def fused_urdf(loop) -> "FusedUrdf | None":
    """The fused steps of ``loop``, or None where they do not cover it (UrdfArm.fused_loop,
    which CartesianLoop asks)."""
    model = loop.model
    if (not isinstance(model, UrdfArm) or loop.plant_model is not None
            or loop.setpoint_map is not None or model.n_joints != model.task_dim
            or loop.variant not in ("basic", "compensated")):
        return None
    return FusedUrdf(loop)


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    _, _, x, info = dgesv(a, b)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


class _Pose:
    """One kinematics pass at q: x (m,), J (m, n), the task rows of the frame Jacobian (m, 6)
    before the sensor map, the raw angular rows (3, n) and the rotation-vector map A (3, 3).

    Read as a Kinematics (x, jacobian, base_jacobian, jdot_qdot = 0) where UrdfArm keeps it as
    its inverse kinematics' warm start."""

    __slots__ = ("q", "x", "jacobian", "base_rows", "angular", "r", "a", "lu", "base", "owner")

    def __init__(self, q, x, jacobian, base_rows, angular, r, a, owner):
        self.q, self.x, self.jacobian, self.base_rows = q, x, jacobian, base_rows
        self.angular, self.r, self.a, self.lu, self.base = angular, r, a, None, None
        self.owner = owner

    @property
    def base_jacobian(self) -> np.ndarray:
        return self.owner._base_jacobian(self)

    @property
    def jdot_qdot(self) -> np.ndarray:
        return np.zeros(self.x.size)


class FusedUrdf:
    """setpoints, admittance and plant of a CartesianLoop on a UrdfArm; see the module."""

    def __init__(self, loop) -> None:
        arm = loop.model
        self.loop, self.arm = loop, arm
        self.pin, self.model, self.data = arm._pin, arm.model, arm._data
        self.frame_id, self.n, self.m = arm.end_effector, arm.n_joints, arm.task_dim
        self.spatial = arm.task == "spatial"
        self.config, self.velocity = arm._config, np.zeros(arm.model.nv)
        self.zero = np.zeros(arm.model.nv)
        self.dual = arm._dual  # X^T or None (sensor at the root)
        self.adjoint = arm.sensor_adjoint
        self.frame = arm._pin.LOCAL_WORLD_ALIGNED
        self.p, self.d, self.two_zeta = loop.p, loop.d, 2.0 * loop.damping_ratio
        diagonal = np.diag(np.diag(loop.p))
        self.p_diagonal = np.diag(loop.p).copy() if np.array_equal(diagonal, loop.p) else None
        self._moment = (None, True)  # (F as bytes, F has a moment): the tip load's last check
        imp = loop.impedance
        self.inertia_d, self.damping_d = imp.inertia, imp.damping
        self.eye = np.eye(self.m)
        self._last = None  # (_Pose at q_d, q_d' (n,)) of the last set-points: a cache

    # -- kinematics --------------------------------------------------------------------------
    def _pose(self, q: np.ndarray) -> _Pose:
        """x, J and the pieces the admittance reuses, from one pass at q (UrdfArm's
        _kinematics_from_data without velocity)."""
        pin, model, data = self.pin, self.model, self.data
        self.config[7:] = q
        frame = pin.computeFrameJacobian(model, data, self.config, self.frame_id, self.frame)
        placement = data.oMf[self.frame_id].homogeneous  # set by computeFrameJacobian
        rotation, translation = placement[:3, :3], placement[:3, 3]
        if self.spatial:
            relative = rotation @ self.arm._rotation_ref_t
            r = pin.log3(relative)
            a = pin.Jlog3(relative) @ relative.T
            rows = np.concatenate((frame[:3], a @ frame[3:]))  # the task matrix T @ frame
            return _Pose(q, np.concatenate((translation, r)), rows[:, 6:], rows[:, :6],
                         frame[3:, 6:], r, a, self)
        ref = self.arm._phi_ref
        phi = math.atan2(rotation[1, 0], rotation[0, 0])
        phi = ref + (phi - ref + math.pi) % TWO_PI - math.pi
        rows = frame[PLANAR_ROWS]
        return _Pose(q, np.array([translation[0], translation[1], phi]), rows[:, 6:],
                     rows[:, :6], None, None, None, self)

    def _base_jacobian(self, pose: _Pose) -> np.ndarray:
        if pose.base is None:
            base = pose.base_rows if self.dual is None else pose.base_rows @ self.adjoint
            pose.base = base if self.spatial else base[:, PLANAR_ROWS]
        return pose.base

    def _factor(self, pose: _Pose):
        if pose.lu is None:
            lu, piv, info = dgetrf(pose.jacobian)
            if info > 0:
                raise np.linalg.LinAlgError("Singular matrix")
            pose.lu = (lu, piv)
        return pose.lu

    # -- the loop's evaluations (CartesianLoop's FUSED_METHODS) -------------------------------
    def rhs(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """z' of the closed loop, as CartesianLoop.rhs."""
        n, m = self.n, self.m
        q, dq, x_d, dx_d = z[:n], z[n:2 * n], z[2 * n:2 * n + m], z[2 * n + m:]
        q_d, dq_d = self.setpoints(x_d, dx_d)
        ddq, f_b = self.plant(q, dq, q_d, dq_d, f_ext)
        return np.concatenate((dq, ddq, dx_d, self.admittance(x_d, dx_d, q_d, dq_d, f_b)))

    def measured_wrench(self, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """F_b (m,) in state z, as CartesianLoop.measured_wrench."""
        n, m = self.n, self.m
        q_d, dq_d = self.setpoints(z[2 * n:2 * n + m], z[2 * n + m:])
        return self.plant(z[:n], z[n:2 * n], q_d, dq_d, f_ext)[1]

    def sample_outputs(self, states: np.ndarray, forces: np.ndarray):
        """(pose, x_d, F_b) (N, m) of simulation samples, in simulation._sample_outputs' order."""
        n, m = self.n, self.m
        poses = np.array([self._pose(z[:n]).x for z in states])
        wrenches = np.array([self.measured_wrench(z, f) for z, f in zip(states, forces)])
        return poses, states[:, 2 * n:2 * n + m].copy(), wrenches

    # -- set-points --------------------------------------------------------------------------
    def setpoints(self, x_d: np.ndarray, dx_d: np.ndarray):
        """(q_d, q_d') as CartesianLoop.setpoints: UrdfArm.inverse_kinematics, then J^-1 x_d'."""
        pose = self.inverse_kinematics(x_d)
        lu, piv = self._factor(pose)
        dq_d = dgetrs(lu, piv, dx_d)[0]
        self._last = (pose, dq_d)
        return pose.q, dq_d

    def inverse_kinematics(self, x: np.ndarray) -> _Pose:
        """UrdfArm.inverse_kinematics from its warm start; the converged pass is returned and
        left as the arm's warm start."""
        arm = self.arm
        solved, last = arm._solved, self._last
        if solved is None:
            q = arm.q_ref.copy()
        elif last is not None and solved[0] is last[0].q:  # our own pass: its LU is known
            pose = last[0]
            q = pose.q + dgetrs(*self._factor(pose), x - pose.x)[0]
        else:
            q = solved[0] + _solve(solved[1].jacobian, x - solved[1].x)
        for _ in range(IK_MAX_ITERATIONS):
            arm._solved = None
            pose = self._pose(q)
            error = pose.x - x
            if not self.spatial:
                error[2] = (error[2] + math.pi) % TWO_PI - math.pi
            if abs(error).max() < IK_TOLERANCE:
                pose.q = q.copy()
                arm._solved = (pose.q, pose)  # read as its Kinematics
                return pose
            jac = pose.jacobian
            try:
                step = _solve(jac, error)
            except np.linalg.LinAlgError:
                step = None
            if step is None or abs(step).max() > IK_MAX_STEP:  # near a singularity: damp
                step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * self.eye, error)
            q = q - step
        raise ConfigurationError(
            f"inverse kinematics did not converge for x_d = {np.round(x, 6).tolist()} within "
            f"{IK_MAX_ITERATIONS} steps (out of reach, or through a singularity)")

    # -- admittance --------------------------------------------------------------------------
    def admittance(self, x_d, dx_d, q_d, dq_d, f_b) -> np.ndarray:
        """x_d'' of (24) or (28) at (q_d, q_d'), as CartesianLoop.admittance."""
        last = self._last
        if last is not None and (last[0].q is q_d or np.array_equal(last[0].q, q_d)):
            pose = last[0]
        else:
            pose = self._pose(np.array(q_d, dtype=float))
        pin, model, data, config, velocity = (self.pin, self.model, self.data, self.config,
                                              self.velocity)
        config[7:], velocity[6:] = q_d, dq_d
        mass = pin.crba(model, data, config)[:6, 6:]
        root = pin.nonLinearEffects(model, data, config, velocity)[:6]  # C_1 q' + g_b, root
        mass, root = ((mass.copy(), root.copy()) if self.dual is None
                      else (self.dual @ mass, self.dual @ root))
        if not self.spatial:
            mass, root = mass[PLANAR_ROWS], root[PLANAR_ROWS]
        jdot_qdot = self._jdot_qdot(pose, dq_d)
        lu, piv = self._factor(pose)
        coupling = dgetrs(lu, piv, mass.T, trans=1)[0].T  # Lambda_c = M_c J^-1
        # (24) times J_b^T: (J_b^T Lambda_d - Lambda_c) x_d'' = F_b + C_1 q_d' + g_b
        #   - Lambda_c J' q_d' - J_b^T (D_d x_d' + stiffness term)
        base_t = self._base_jacobian(pose).T
        inertia = base_t @ self.inertia_d - coupling
        rhs = f_b + root - coupling @ jdot_qdot - base_t @ (
            self.damping_d @ dx_d + self.loop.stiffness_term(x_d, q_d, pose.jacobian))
        return _solve(inertia, rhs)

    def _jdot_qdot(self, pose: _Pose, dq: np.ndarray) -> np.ndarray:
        """J'(q, q') q' in task coordinates (UrdfArm._kinematics_from_data with dq)."""
        if not dq.any():
            return np.zeros(self.m)
        pin, model, data = self.pin, self.model, self.data
        self.velocity[6:] = dq
        pin.forwardKinematics(model, data, self.config, self.velocity, self.zero)
        acc = pin.getFrameClassicalAcceleration(model, data, self.frame_id, self.frame).vector
        if not self.spatial:
            return acc[PLANAR_ROWS]
        rotational = pose.a @ acc[3:] + _inverse_left_jacobian_rate(pose.r, pose.angular @ dq,
                                                                    pose.a)
        return np.concatenate((acc[:3], rotational))

    # -- plant -------------------------------------------------------------------------------
    def plant(self, q, dq, q_d, dq_d, f_ext):
        """(q'' (n,), F_b (m,)) as CartesianLoop.plant: (4) under (25), and (5)."""
        pin, model, data, config, velocity = (self.pin, self.model, self.data, self.config,
                                              self.velocity)
        config[7:], velocity[6:] = q, dq
        pin.computeAllTerms(model, data, config, velocity)  # M, nle, joint Jacobians
        full_mass, nle = data.M, data.nle
        mass = full_mass[6:, 6:].copy()
        root_mass, root_nle = full_mass[:6, 6:].copy(), nle[:6].copy()
        bias = nle[6:] - pin.computeGeneralizedGravity(model, data, config)[6:]  # C q'
        if self.d is None:  # V^T M V = I, P V = M V diag(lambda): M^-1 = V V^T, and D
            values, vectors = _generalized_eigen(self.p, mass)
            scaled = mass @ vectors  # D = 2 zeta (M V) diag(lambda^1/2) (M V)^T
            damped = scaled @ (self.two_zeta * np.sqrt(values) * ((dq_d - dq) @ scaled))
        else:
            vectors, damped = None, self.d @ (dq_d - dq)
        torque = (self.p_diagonal * (q_d - q) if self.p_diagonal is not None
                  else self.p @ (q_d - q)) + damped - bias
        tau_root = tau_b = None
        if f_ext.any():
            tau_root, tau_b, tau_m = self._load(q, f_ext)
            torque = torque + tau_m
        ddq = _solve(mass, torque) if vectors is None else vectors @ (torque @ vectors)
        root = root_mass @ ddq + root_nle  # M_c q'' + C_1 q' + g_b about the root, root axes
        if tau_root is not None:
            root = root - tau_root
        wrench = root if self.dual is None else self.dual @ root
        if not self.spatial:
            wrench = wrench[PLANAR_ROWS]
        return ddq, (-wrench if tau_b is None else tau_b - wrench)

    def _load(self, q, f_ext):
        """(tau_ext,b about the root (6,), None, tau_ext,m (n,)) of the wrench at the tip, from
        the pass at q; at the loop's contact (None, tau_ext,b (m,), tau_ext,m) by the model."""
        if self.loop.contact is not None:
            return (None, *self.arm.external_torques(q, f_ext, self.loop.contact))
        pin, model, data = self.pin, self.model, self.data
        pin.updateFramePlacement(model, data, self.frame_id)
        frame = pin.getFrameJacobian(model, data, self.frame_id, self.frame)
        if self.spatial and self._has_moment(f_ext):
            relative = data.oMf[self.frame_id].rotation @ self.arm._rotation_ref_t
            a = pin.Jlog3(relative) @ relative.T
            wrench = np.concatenate((f_ext[:3], a.T @ f_ext[3:]))  # T^T F
        elif self.spatial:  # a pure force: T^T F = F
            wrench = f_ext
        else:
            wrench = np.zeros(6)
            wrench[PLANAR_ROWS] = f_ext
        generalized = frame.T @ wrench
        return generalized[:6], None, generalized[6:]

    def _has_moment(self, f_ext: np.ndarray) -> bool:
        """Whether the task wrench has a moment part (memoized on the wrench's bytes)."""
        key = f_ext.tobytes()
        if key != self._moment[0]:
            self._moment = (key, bool(f_ext[3:].any()))
        return self._moment[1]


def damping_of(mass: np.ndarray, p: np.ndarray, ratio: float) -> np.ndarray:
    """The double-diagonalization D for (M, P) by one generalized eigenproblem (see module):
    P V = M V diag(lambda), V^T M V = I, D = 2 zeta (M V) diag(lambda^1/2) (M V)^T."""
    values, vectors = _generalized_eigen(p, mass)
    scaled = mass @ vectors
    return (2.0 * ratio) * (scaled * np.sqrt(values)) @ scaled.T


def _generalized_eigen(p: np.ndarray, mass: np.ndarray):
    """(lambda, V) of P V = M V diag(lambda) with V^T M V = I (LAPACK dsygv), the pair the
    plant's damping and ``damping_of`` both read."""
    values, vectors, info = dsygv(p, mass)
    if info != 0:
        raise np.linalg.LinAlgError("the mass matrix is not positive definite")
    return values, vectors
