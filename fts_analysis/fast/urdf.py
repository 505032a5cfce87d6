"""The Cartesian loop's three model-facing steps on a URDF arm, with the fewest Pinocchio passes.

CartesianLoop (loops/cartesian.py) writes the set-point map, the plant and the admittance once
for every robot model, through the model's ``kinematics``/``terms``; on a UrdfArm each of those
costs 25-60 us, mostly in building arrays Pinocchio has already computed. Here the same
equations run on the Pinocchio data directly:

- set-points: the inverse kinematics of UrdfArm (same predictor, iteration, tolerance and warm
  start ``arm.workspace.solved``; the predictor's q is kept only below PREDICTOR_TOLERANCE), each
  iterate one kinematics pass; the converged pass leaves J(q_d),
  J_b(q_d), the rotation-vector map and the LU of J, and q_d' = J^-1 x_d' uses that LU;
- admittance (24)/(28) at (q_d, q_d'): one crba and one nonLinearEffects at q_d (only their
  base rows: M_c and C_1 q_d' + g_b, the sum the law needs) and the classical acceleration for
  J' q_d'; the kinematics come from the set-point map's last pass where it is the same q_d;
- plant (4) under (25) and F_b (5): one computeAllTerms and one gravity at (q, q'), the tip
  load's J^T F from the same pass, the double-diagonalization damping from one generalized
  symmetric eigenproblem P v = lambda M v (LAPACK dsygv): with V^T M V = I,
  D = 2 zeta (M V) diag(lambda^1/2) (M V)^T, the same D as M = Q^T Q, P = Q^T K0 Q, applied
  as q'' = V (V^T tau + 2 zeta lambda^1/2 V^T M (q_d' - q')) (``damped_acceleration``);
- a spatial task's F_b and admittance work about the root (see FusedUrdf.__init__), so the
  right-hand side never maps a wrench to the sensor; only ``plant`` and ``admittance`` do.

Every product is ndarray.dot: on these 3- to 12-sized arrays NumPy's ``@`` costs twice as much
(0.62 against 0.31 us), and the right-hand side makes about 20 of them.

Covered: a UrdfArm with n = m, or a redundant one (n > m) with the null-space set-point map of
loops/setpoint.py (J_e = [J; Z^T] in J's place: the set-points solve J_e, the admittance's
Lambda_c = M_c J^# takes the first m columns of M_c J_e^-1), spatial or planar task (a position
task runs the readable loop), as the controller's model and the plant
(no [plant]), the load at the tip or at a contact (the contact's torques through the model),
(24) and (28) with either solver of (27) (the exact one through CartesianLoop). Everything else
runs the general code (``fused_urdf`` returns None); a redundant arm's loop the whole twin
does not cover (a miscalibrated sensor) keeps the fused plant alone (``fused_urdf_plant``).
CartesianLoop takes the fused methods (rhs, setpoints, plant, admittance, measured_wrench)
through UrdfArm.fused_loop, as it takes the planar arm's (fast/planar3.py).
tests/fast/test_urdf.py holds every step to the general route (``fused_evaluation=False``)
to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg.lapack import dgesv, dgetrf, dgetrs, dsygv

from fts_analysis.models.base import setpoint_map_failure
from fts_analysis.models.urdf_arm import (
    IK_MAX_ITERATIONS,
    IK_MAX_STEP,
    IK_TOLERANCE,
    UrdfArm,
    inverse_kinematics_failure,
    inverse_left_jacobian_rate,
)

PLANAR_ROWS = [0, 1, 5]
COVERED_TASKS = ("spatial", "planar")  # a position task runs the readable loop (not fused yet)
TWO_PI = 2.0 * math.pi
# The predictor's q is kept only where f(q) is this close to x_d (2-norm); after a Newton step
# the general IK_TOLERANCE holds (2-norm, at most stricter than UrdfArm's max-norm). At 1e-12 the
# kept q depends, within the tolerance, on where the iteration started (the last set-point): the
# PD's P M^-1 (up to 1e8 1/s^2 on arm6's wrist) turned that into noise of ~3e-6 in q'' (2e-10 at
# 1e-14, tests/fast/test_urdf.py), and LSODA spent ~15 % more right-hand sides on average for it
# (benchmarks/bench_urdf_loop.py).
PREDICTOR_TOLERANCE = 1e-14


def fused_urdf(loop) -> "FusedUrdf | None":
    """The fused steps of ``loop``, or None where they do not cover it (UrdfArm.fused_loop,
    which CartesianLoop asks)."""
    model = loop.model
    if (not isinstance(model, UrdfArm) or model.task not in COVERED_TASKS
            or loop.plant_model is not None
            or (loop.setpoint_map is None and model.n_joints != model.task_dim)
            or loop.variant not in ("basic", "compensated")):
        return None
    return FusedUrdf(loop)


def fused_urdf_plant(loop) -> "UrdfPlant | None":
    """The fused plant alone of a redundant arm's loop (n > m: the null-space set-point map of
    loops/setpoint.py) that the whole twin does not cover (a miscalibrated sensor), or None."""
    model = loop.model
    if (not isinstance(model, UrdfArm) or model.task not in COVERED_TASKS
            or loop.plant_model is not None or loop.setpoint_map is None):
        return None
    return UrdfPlant(loop)


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    _, _, x, info = dgesv(a, b)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


class _Pose:
    """One kinematics pass at q: x (m,), J (m, n), the task rows of the frame Jacobian (m, 6)
    before the sensor map, the raw angular rows (3, n), the rotation-vector map A (3, 3) and
    ``square`` (n, n), the matrix the set-points solve with: J, or a redundant arm's extended
    Jacobian J_e = [J; Z^T] (loops/setpoint.py).

    Read as a Kinematics (x, jacobian, base_jacobian, jdot_qdot = 0) where UrdfArm keeps it as
    its inverse kinematics' warm start."""

    __slots__ = ("q", "x", "jacobian", "base_rows", "angular", "r", "a", "lu", "base", "owner",
                 "rate", "curvature", "square")

    def __init__(self, q, x, jacobian, base_rows, angular, r, a, owner):
        self.q, self.x, self.jacobian, self.base_rows = q, x, jacobian, base_rows
        self.square = (jacobian if owner.posture is None
                       else np.concatenate((jacobian, owner.posture)))
        self.angular, self.r, self.a, self.lu, self.base = angular, r, a, None, None
        # x_d' (m,) of the set-points at this pass and J' q_d' q_d' there (the right-hand
        # side's admittance): the inverse kinematics' second-order predictor
        self.owner, self.rate, self.curvature = owner, None, None

    @property
    def base_jacobian(self) -> np.ndarray:
        return self.owner._base_jacobian(self)

    @property
    def jdot_qdot(self) -> np.ndarray:
        return np.zeros(self.x.size)


class UrdfPlant:
    """The plant (4) under (25) and F_b (5) of a CartesianLoop on a UrdfArm; see the module.
    Alone (``fused_urdf_plant``) for a redundant arm, whose null-space set-point map and
    admittance stay in loops/; FusedUrdf adds the set-points and the admittance."""

    def __init__(self, loop) -> None:
        arm = loop.model
        self.loop, self.arm = loop, arm
        import pinocchio as pin  # heavy (about 0.2 s); loaded only for URDF arms

        self.pin, self.model, self.data = pin, arm.model, arm.workspace.data
        self.frame_id, self.n, self.m = arm.end_effector, arm.n_joints, arm.task_dim
        self.spatial = arm.task == "spatial"
        self.config, self.velocity = arm.workspace.config, np.zeros(arm.model.nv)
        self.zero = np.zeros(arm.model.nv)
        self.dual = arm.sensor_dual  # X^T or None (sensor at the root)
        # wrench coordinates W of the plant's F_b and the admittance: a spatial task's in the
        # root's (J_b^T = X^T B^T, B the frame Jacobian's root columns, so (24) times J_b^T
        # carries X^T on every term and is solved without it); a planar task's the sensor's rows
        self.undual = (np.linalg.inv(self.dual) if self.spatial and self.dual is not None
                       else None)
        self.adjoint = arm.sensor_adjoint
        self.frame = pin.LOCAL_WORLD_ALIGNED
        self.p, self.d, self.two_zeta = loop.p, loop.d, 2.0 * loop.damping_ratio
        diagonal = np.diag(np.diag(loop.p))
        self.p_diagonal = np.diag(loop.p).copy() if np.array_equal(diagonal, loop.p) else None
        self._load_flags = (None, False, False)  # (F as bytes, F != 0, F has a moment)
        self._eigen_work = (np.empty((self.n, self.n), order="F"),
                            np.empty((self.n, self.n), order="F"))

    def _in_w(self, rows: np.ndarray) -> np.ndarray:
        """Root rows (6, ...) in the wrench coordinates W (see __init__)."""
        if self.spatial:
            return rows
        return (rows if self.dual is None else self.dual.dot(rows))[PLANAR_ROWS]

    # -- plant -------------------------------------------------------------------------------
    def plant(self, q, dq, q_d, dq_d, f_ext):
        """(q'' (n,), F_b (m,)) as CartesianLoop.plant: (4) under (25), and (5)."""
        ddq, wrench = self._plant(q, dq, q_d, dq_d, f_ext)
        return ddq, (wrench if self.undual is None else self.dual.dot(wrench))

    def _plant(self, q, dq, q_d, dq_d, f_ext):
        """(q'', F_b in W): M q'' = P (q_d - q) + D (q_d' - q') + g - (C q' + g) + tau_ext,m."""
        pin, model, data, config, velocity = (self.pin, self.model, self.data, self.config,
                                              self.velocity)
        config[7:], velocity[6:] = q, dq
        pin.computeAllTerms(model, data, config, velocity)  # M, nle, joint Jacobians
        full_mass, nle = data.M, data.nle  # views: no later call here writes them
        mass = full_mass[6:, 6:]
        torque = (pin.computeGeneralizedGravity(model, data, config) - nle)[6:] + (
            self.p_diagonal * (q_d - q) if self.p_diagonal is not None else self.p.dot(q_d - q))
        flags, key = self._load_flags, f_ext.tobytes()
        if key != flags[0]:
            flags = self._load_flags = (key, bool(f_ext.any()), bool(f_ext[3:].any()))
        _, loaded, moment = flags
        if loaded:
            tau_root, tau_m = self._load(q, f_ext, moment)
            torque = torque + tau_m
        if self.d is None:
            ddq = damped_acceleration(mass, self.p, self.two_zeta, torque, dq_d - dq,
                                      self._eigen_work)
        else:
            ddq = _solve(mass, torque + self.d.dot(dq_d - dq))
        root = full_mass[:6, 6:].dot(ddq) + nle[:6]  # M_c q'' + C_1 q' + g_b, root axes
        return ddq, self._in_w(tau_root - root if loaded else -root)  # (5)

    def _load(self, q, f_ext, moment: bool):
        """tau_ext (root rows (6,), joints (n,)) of the wrench at the tip, from the pass at q, or
        at the loop's contact by the model."""
        if self.loop.contact is not None:
            generalized = self.arm.contact_torques(q, f_ext, self.loop.contact)
            return generalized[:6], generalized[6:]
        pin, model, data = self.pin, self.model, self.data
        frame = pin.getFrameJacobian(model, data, self.frame_id, self.frame)  # sets oMf too
        if self.spatial and moment:
            relative = data.oMf[self.frame_id].rotation.dot(self.arm.rotation_ref_t)
            wrench = np.concatenate((f_ext[:3], pin.Jlog3(relative).dot(f_ext[3:])))  # T^T F
        elif self.spatial:  # a pure force: T^T F = F
            wrench = f_ext
        else:
            wrench = np.zeros(6)
            wrench[PLANAR_ROWS] = f_ext
        generalized = frame.T.dot(wrench)
        return generalized[:6], generalized[6:]


class FusedUrdf(UrdfPlant):
    """setpoints, admittance and plant of a CartesianLoop on a UrdfArm; see the module."""

    def __init__(self, loop) -> None:
        super().__init__(loop)
        imp = loop.impedance
        self.inertia_d, self.damping_d = imp.inertia, imp.damping
        # (24): D_d x_d' + K_d (x_d - x_0) = [K_d D_d] ((x_d, x_d') - (x_0, 0)), one product
        self.spring = np.hstack([imp.stiffness, imp.damping]) if loop.variant == "basic" else None
        self.spring_origin = np.concatenate([loop.x0, np.zeros(self.m)])
        self.eye = np.eye(self.n)
        self._last = None  # (_Pose at q_d, q_d' (n,)) of the last set-points: a cache
        # a redundant arm's posture task Z^T (q_d - q0) = 0 (loops/setpoint.py): J_e = [J; Z^T]
        # takes J's place in the set-points, J^# = J_e^-1 [I_m; 0] J^-1's in the admittance
        mapping = loop.setpoint_map
        self.posture = None if mapping is None else mapping.posture_rows
        self.posture_origin = None if mapping is None else mapping.posture_rows.dot(mapping.q0)
        self.origin = None if mapping is None else mapping.origin  # (q0, x0, J^#(q0))
        self.task_zeros = np.zeros(self.n - self.m)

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
            relative = rotation.dot(self.arm.rotation_ref_t)
            r = pin.log3(relative)
            # A = Jlog3(R) R^T = Jr^-1(r) R^T = Jl^-1(r) = Jr^-1(r)^T: the transpose, no product
            a = pin.Jlog3(relative).T
            rows = frame.copy()  # the task matrix T @ frame: rows 3-5 are A times the angular
            np.dot(a, frame[3:], out=rows[3:])
            return _Pose(q, np.concatenate((translation, r)), rows[:, 6:], rows[:, :6],
                         frame[3:, 6:], r, a, self)
        ref = self.arm.phi_ref
        phi = math.atan2(rotation[1, 0], rotation[0, 0])
        phi = ref + (phi - ref + math.pi) % TWO_PI - math.pi
        rows = frame[PLANAR_ROWS]
        return _Pose(q, np.array([translation[0], translation[1], phi]), rows[:, 6:],
                     rows[:, :6], None, None, None, self)

    def _base_jacobian(self, pose: _Pose) -> np.ndarray:
        if pose.base is None:
            base = pose.base_rows if self.dual is None else pose.base_rows.dot(self.adjoint)
            pose.base = base if self.spatial else base[:, PLANAR_ROWS]
        return pose.base

    def _factor(self, pose: _Pose):
        if pose.lu is None:
            lu, piv, info = dgetrf(pose.square)
            if info > 0:
                raise np.linalg.LinAlgError("Singular matrix")
            pose.lu = (lu, piv)
        return pose.lu

    # -- the loop's evaluations (CartesianLoop's FUSED_METHODS) -------------------------------
    def rhs(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """z' of the closed loop, as CartesianLoop.rhs."""
        n, m = self.n, self.m
        q, dq, desired = z[:n], z[n:2 * n], z[2 * n:]  # desired = (x_d, x_d')
        pose, dq_d = self._setpoints(desired[:m], desired[m:])
        ddq, wrench = self._plant(q, dq, pose.q, dq_d, f_ext)
        spring = (self.spring.dot(desired - self.spring_origin) if self.spring is not None
                  else self._spring(desired[:m], desired[m:], pose))
        return np.concatenate((dq, ddq, desired[m:],
                               self._admit(pose, dq_d, wrench, spring, predictor=True)))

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
        pose, dq_d = self._setpoints(x_d, dx_d)
        return pose.q, dq_d

    def _setpoints(self, x_d: np.ndarray, dx_d: np.ndarray):
        """(the inverse kinematics' last pass, at q_d; q_d' = J^-1 x_d' (J^# x_d') by its LU)."""
        pose = self.inverse_kinematics(x_d)
        lu, piv = self._factor(pose)
        dq_d = dgetrs(lu, piv, dx_d if self.posture is None else self._extended(dx_d))[0]
        pose.rate, self._last = dx_d.copy(), (pose, dq_d)  # (odeint's z is its own buffer)
        return pose, dq_d

    def _extended(self, task: np.ndarray) -> np.ndarray:
        """A task vector (m,) of a redundant arm as the right-hand side of J_e: (task, 0)."""
        return np.concatenate((task, self.task_zeros))

    def inverse_kinematics(self, x: np.ndarray) -> _Pose:
        """UrdfArm.inverse_kinematics from its warm start; the converged pass is returned and
        left as the arm's warm start. A redundant arm solves (f(q), Z^T q) = (x, Z^T q0) as
        loops/setpoint.NullspaceSetpoint does: from the last set-point, and where that does not
        converge from the map's origin."""
        if self.posture is not None:
            last = self._last
            pose = None if last is None else self._newton(self._predictor(last[0], x), x)
            if pose is None:
                q_origin, x_origin, inverse = self.origin
                pose = self._newton(q_origin + inverse.dot(x - x_origin), x)
            if pose is None:
                raise setpoint_map_failure(x, IK_MAX_ITERATIONS)
            return pose
        arm = self.arm
        solved, last = arm.workspace.solved, self._last
        if solved is None:
            q = arm.q_ref.copy()
        elif last is not None and solved[0] is last[0].q:  # our own pass: its LU is known
            q = self._predictor(last[0], x)
        else:
            q = solved[0] + _solve(solved[1].jacobian, x - solved[1].x)
        pose = self._newton(q, x)
        if pose is None:
            raise inverse_kinematics_failure(x)
        return pose

    def _newton(self, q: np.ndarray, x: np.ndarray) -> _Pose | None:
        """Newton steps on J (J_e) from q to the set-point of x: its last pass, or None."""
        arm, redundant = self.arm, self.posture is not None
        tolerance = PREDICTOR_TOLERANCE ** 2  # on |f(q) - x|_2^2: it bounds the max-norm's square
        for _ in range(IK_MAX_ITERATIONS):  # every q here is a fresh array, which the pose keeps
            arm.workspace.solved = None
            pose = self._pose(q)
            error = pose.x - x
            if not self.spatial:
                error[2] = (error[2] + math.pi) % TWO_PI - math.pi
            if redundant:
                error = np.concatenate((error, self.posture.dot(q) - self.posture_origin))
            if error.dot(error) < tolerance:  # (NaN fails: the iteration goes on, as in UrdfArm)
                if not redundant:
                    arm.workspace.solved = (pose.q, pose)  # read as its Kinematics
                return pose
            jac = pose.square
            try:
                step = _solve(jac, error)
            except np.linalg.LinAlgError:
                step = None
            if step is None or abs(step).max() > IK_MAX_STEP:  # near a singularity: damp
                step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * self.eye, error)
            q, tolerance = q - step, IK_TOLERANCE ** 2
        return None

    def _predictor(self, pose: _Pose, x: np.ndarray) -> np.ndarray:
        """q near f^-1(x) from the last pass: q + J^-1 (dx - s^2/2 J' q' q') with dx = x - f(q).

        Along the last x_d' = v, x(s) = f(q) + s v + s^2/2 x'' and J q'' = x'' - J' q' q'
        (q' = J^-1 v), so with s = dx.v / v.v this is q(s) to third order in s where the
        right-hand side's admittance left J' q' q' (the first-order predictor elsewhere).
        LSODA's next point lies mostly along v: on arm6 the passes per right-hand side went
        from 1.57 to 1.21.
        """
        dx = x - pose.x
        if pose.curvature is not None:
            scale = pose.rate.dot(pose.rate)
            if scale > 0.0:
                s = dx.dot(pose.rate) / scale
                dx = dx - (0.5 * s * s) * pose.curvature
        if self.posture is not None:
            dx = self._extended(dx)
        return pose.q + dgetrs(*self._factor(pose), dx)[0]

    # -- admittance --------------------------------------------------------------------------
    def admittance(self, x_d, dx_d, q_d, dq_d, f_b) -> np.ndarray:
        """x_d'' of (24) or (28) at (q_d, q_d'), as CartesianLoop.admittance."""
        last = self._last
        if last is not None and (last[0].q is q_d or np.array_equal(last[0].q, q_d)):
            pose = last[0]
        else:
            pose = self._pose(np.array(q_d, dtype=float))
        wrench = f_b if self.undual is None else self.undual.dot(f_b)
        return self._admit(pose, np.asarray(dq_d, dtype=float), wrench,
                           self._spring(x_d, dx_d, pose))

    def _spring(self, x_d, dx_d, pose: _Pose) -> np.ndarray:
        """D_d x_d' plus the stiffness term of (24) or (28)."""
        return self.damping_d.dot(dx_d) + self.loop.stiffness_term(x_d, pose.q, pose.jacobian)

    def _admit(self, pose: _Pose, dq_d, wrench, spring, predictor=False) -> np.ndarray:
        """x_d'' of (24) times J_b^T, in W (see __init__): with Lambda_c = M_c J^-1,
        (J_b^T Lambda_d - Lambda_c) x_d'' = F_b + C_1 q_d' + g_b - Lambda_c J' q_d'
        - J_b^T (D_d x_d' + stiffness term). ``predictor``: q_d' = J^-1 x_d' of the pose's
        set-points, so J' q_d' q_d' serves the next inverse kinematics (_predictor)."""
        pin, model, data, config = self.pin, self.model, self.data, self.config
        config[7:], self.velocity[6:] = pose.q, dq_d
        # views of Pinocchio's M and nle: no later call here writes them
        mass = self._in_w(pin.crba(model, data, config)[:6, 6:])
        root = self._in_w(pin.nonLinearEffects(model, data, config, self.velocity)[:6])
        jdot_qdot = self._jdot_qdot(pose, dq_d)
        if predictor:
            pose.curvature = jdot_qdot
        lu, piv = self._factor(pose)
        coupling = dgetrs(lu, piv, mass.T, trans=1)[0].T  # Lambda_c = M_c J^-1 (J_e^-1)
        if self.posture is not None:
            coupling = coupling[:, :self.m]  # M_c J^# = M_c J_e^-1 [I_m; 0]
        base_t = pose.base_rows.T if self.spatial else self._base_jacobian(pose).T
        inertia = base_t.dot(self.inertia_d) - coupling
        rhs = wrench + root - coupling.dot(jdot_qdot) - base_t.dot(spring)
        return _solve(inertia, rhs)

    def _jdot_qdot(self, pose: _Pose, dq: np.ndarray) -> np.ndarray:
        """J'(q, q') q' in task coordinates (UrdfArm._kinematics_from_data with dq), at the
        configuration and velocity ``_admit`` set."""
        pin, model, data = self.pin, self.model, self.data
        pin.forwardKinematics(model, data, self.config, self.velocity, self.zero)
        acc = pin.getFrameClassicalAcceleration(model, data, self.frame_id, self.frame).vector
        if not self.spatial:
            return acc[PLANAR_ROWS]
        omega = pose.angular.dot(dq)
        rate = inverse_left_jacobian_rate(pose.r.tolist(), omega.tolist(),
                                          pose.a.dot(omega).tolist())
        ax, ay, az, *_ = acc.tolist()
        wx, wy, wz = pose.a.dot(acc[3:]).tolist()  # A w' + A' w: the rotation vector's rows
        return np.array([ax, ay, az, wx + rate[0], wy + rate[1], wz + rate[2]])


def damped_acceleration(mass: np.ndarray, p: np.ndarray, two_zeta: float, torque: np.ndarray,
                        rate_error: np.ndarray, work=None) -> np.ndarray:
    """M^-1 (tau + D e) (n,) with D the double diagonalization of (M, P), e = q_d' - q'.

    One generalized eigenproblem P V = M V diag(lambda), V^T M V = I (LAPACK dsygv): then
    M^-1 = V V^T and D = 2 zeta (M V) diag(lambda^1/2) (M V)^T (the same D as M = Q^T Q,
    P = Q^T K0 Q), so M^-1 (tau + D e) = V (V^T tau + 2 zeta lambda^1/2 V^T M e), with neither
    D nor M^-1 formed. ``work``: two (n, n) Fortran-ordered arrays that dsygv may overwrite
    (P and M copied in): bitwise the same result, without the wrapper's own copies and
    allocations (4.1 -> 2.7 us of its 6 x 6 call).
    """
    if work is None:
        values, vectors, info = dsygv(p, mass)
    else:
        np.copyto(work[0], p)
        np.copyto(work[1], mass)
        values, vectors, info = dsygv(work[0], work[1], overwrite_a=1, overwrite_b=1)
    if info != 0:
        raise np.linalg.LinAlgError("the mass matrix is not positive definite")
    return vectors.dot(torque.dot(vectors)
                       + (two_zeta * np.sqrt(values)) * mass.dot(rate_error).dot(vectors))
