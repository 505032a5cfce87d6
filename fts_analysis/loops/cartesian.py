"""The Cartesian admittance loop of Fig. 4 for any robot model.

Plant (4) under the joint PD with gravity compensation (25); set-points q_d = f^-1(x_d),
q_d' = J^-1(q_d) x_d' (a redundant arm, n > m: q_d(x_d) of loops/setpoint.py and its generalized
inverse J^# wherever the paper writes J^-1); the base wrench F_b (5) measured on the plant; the
admittance (24), or (28) with q^(q_d, x_0) from (27), evaluated at q_d as the paper writes it.

State z = (q, q', x_d, x_d'), shape (2 n + 2 m,). With the 1-DOF model (M_c = M, J = J_b = 1,
C_1 = 0, g_b = 0) the loop is (14)-(15), and (28) is (18).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from fts_analysis.case.sections import Contact, Impedance
from fts_analysis.errors import ConfigurationError, FtsError
from fts_analysis.fast import plant_twin_for, twin_for
from fts_analysis.loops.sensor import SensorCalibration
from fts_analysis.loops.setpoint import NullspaceSetpoint
from fts_analysis.models.base import RobotModel, base_wrench_from_terms
from fts_analysis.numerics import small
from fts_analysis.numerics.small import double_diagonalization_damping  # the joint PD's D

EXACT_TOLERANCE = 1e-13  # residual of (27) [N m] at which the Newton iteration stops
EXACT_MAX_ITERATIONS = 50
CONTINUATION_SMALLEST = 1e-4  # the smallest load fraction the continuation tries to add
NEWTON_HALVINGS = 12  # step halvings of the damped Newton before it gives up
SECANT_MAX_ITERATIONS = 40  # Broyden steps of the equilibrium before load continuation
SECANT_FD_STEP = 1e-6  # central-difference step of its first Jacobian, as linearize


def state_jacobian(rhs, z: np.ndarray, f_ext: np.ndarray, step: float,
                   columns=None) -> np.ndarray:
    """d rhs/dz (N, k) of rhs(t, z, F) at (z, f_ext) by central differences, over the state
    entries ``columns`` (all of them by default)."""
    out = []
    for k in range(z.size) if columns is None else columns:
        up, down = z.copy(), z.copy()
        up[k] += step
        down[k] -= step
        out.append((rhs(0.0, up, f_ext) - rhs(0.0, down, f_ext)) / (2 * step))
    return np.column_stack(out)


def central_differences(rhs, z: np.ndarray, f_ext: np.ndarray, step: float):
    """(A, B) = (d rhs/dz, d rhs/dF) of rhs(t, z, F) at (z, f_ext), by central differences."""
    a = state_jacobian(rhs, z, f_ext, step)
    b = np.column_stack([(rhs(0.0, z, f_ext + step * e) - rhs(0.0, z, f_ext - step * e))
                         / (2 * step) for e in np.eye(f_ext.size)])
    return a, b


def _continue(solve, z: np.ndarray, failure) -> np.ndarray:
    """Natural continuation in a share from 0 to 1: ``solve(share, start)`` returns the root at
    ``share`` from the last one; the whole way is tried first, a step that fails is cut in
    four, one that succeeds doubles the next. ConfigurationError(``failure(reached, step,
    err)``) when the step falls below CONTINUATION_SMALLEST."""
    reached, increment = 0.0, 1.0
    while reached < 1.0:
        trial = min(1.0, reached + increment)
        try:
            z = solve(trial, z)
            reached, increment = trial, 2.0 * increment
        except (FtsError, np.linalg.LinAlgError) as err:
            increment /= 4.0
            if increment < CONTINUATION_SMALLEST:
                raise ConfigurationError(failure(reached, increment * 4, err)) from None
    return z


@dataclass(frozen=True)
class RestBlocks:
    """Linearization pieces at rest; rows over (dq, dq', dx_d, dx_d') unless noted.

    ddq (n, N), ddq_f (n, m): joint accelerations; base_wrench (m, N), base_wrench_f (m, m):
    the measured F_b; setpoint_gravity (m, m): G_b J^-1, the slope of g_b(q_d) in x_d;
    jb_inv_t, inertia (Lambda_0 = Lambda_d - J_b^-T Lambda_c), stiffness (K_s), damping (m, m).
    """

    ddq: np.ndarray
    ddq_f: np.ndarray
    base_wrench: np.ndarray
    base_wrench_f: np.ndarray
    setpoint_gravity: np.ndarray
    jb_inv_t: np.ndarray
    inertia: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray


@dataclass(frozen=True)
class CartesianLoop:
    """Closed loop: robot model + joint PD (25) + measured F_b + admittance (24) or (28).

    Parameters
    ----------
    model : RobotModel
    impedance : Impedance
    p : ndarray (n, n)
        PD stiffness gain P.
    d : ndarray (n, n) or None
        PD damping; None designs it by double diagonalization of P against M(q).
    damping_ratio : float
        zeta for the double diagonalization.
    q0 : ndarray (n,)
        Initial configuration; x_0 = f(q0).
    variant : "basic" (24) or "compensated" (28)
    solver : "first-order" or "exact" solution of (27)
    contact : Contact or None
        Where the external wrench acts (None: the tip).
    plant_model : RobotModel or None
        The plant where it differs from the controller's model ([plant]).
    plant_path : callable or None
        share in [0, 1] -> the plant's model that share of the way from ``model`` to
        ``plant_model`` (loops/plant.PlantPath): the model-error homotopy of ``equilibrium``.
    calibration : SensorCalibration or None
        The base sensor's gain, misalignment and bias errors (loops/sensor.py).
    pd_scale : float
        The plant's PD gains P and D against the design's (a servo's torque-constant error):
        the torque is pd_scale (P (q_d - q) + D (q_d' - q')) + g(q).
    """

    model: RobotModel
    impedance: Impedance
    p: np.ndarray
    d: np.ndarray | None
    damping_ratio: float
    q0: np.ndarray
    variant: str = "basic"
    solver: str = "first-order"
    contact: Contact | None = None
    elbow: str = "up"
    plant_model: RobotModel | None = None
    nullspace_stiffness: np.ndarray | None = None  # K_n (n, n) of a redundant arm; None: M(q0)
    plant_path: object = field(default=None, repr=False, compare=False)
    calibration: SensorCalibration | None = None
    pd_scale: float = 1.0  # the plant's joint PD gains, P and D together, times this
    fused_evaluation: bool = True  # False: always the general code below (tests compare)
    x0: np.ndarray = field(init=False, repr=False, compare=False)
    setpoint_map: NullspaceSetpoint | None = field(init=False, repr=False, compare=False)
    twin: object = field(init=False, repr=False, compare=False)
    plant_twin: object = field(init=False, repr=False, compare=False)
    # the unloaded equilibrium of the model-error homotopy, found once (a pure function of the
    # loop: analysis, response and load continuation all start from it)
    error_root: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self) -> None:
        # virtual equilibrium x_0 = f(q0), shape (m,); read on every right-hand side
        object.__setattr__(self, "x0", self.model.kinematics(self.q0).x)
        redundant = self.model.n_joints > self.model.task_dim
        object.__setattr__(self, "setpoint_map", NullspaceSetpoint(
            self.model, self.q0, self.nullspace_stiffness) if redundant else None)
        # fast/'s tested twin of rhs, setpoints, plant, admittance and measured_wrench for this
        # model kind, or None; each of those methods hands over to it in its first lines
        # (a miscalibrated sensor reads through the readable rhs: no twin applies it)
        exact = self.calibration is None and self.pd_scale == 1.0
        object.__setattr__(self, "twin", twin_for(self) if self.fused_evaluation
                           and exact else None)
        # the twin's plant, or where no twin covers the loop a twin of the plant alone
        object.__setattr__(self, "plant_twin", self.twin if self.twin is not None or not
                           self.fused_evaluation or self.pd_scale != 1.0
                           else plant_twin_for(self))

    @property
    def n(self) -> int:
        return self.model.n_joints

    @property
    def m(self) -> int:
        return self.model.task_dim

    @property
    def axes(self) -> tuple:
        """The task coordinates' names (the model's)."""
        return self.model.axes

    def rest_state(self) -> np.ndarray:
        """The unloaded equilibrium: q = q_d = q0 at rest, x_d = x_0."""
        return np.concatenate([self.q0, np.zeros(self.n), self.x0, np.zeros(self.m)])

    def split(self, z: np.ndarray):
        n, m = self.n, self.m
        return z[:n], z[n:2 * n], z[2 * n:2 * n + m], z[2 * n + m:]

    @property
    def redundant(self) -> bool:
        return self.setpoint_map is not None

    def setpoint_inverse(self, jacobian: np.ndarray, square_inverse=np.linalg.inv) -> np.ndarray:
        """The inverse the set-point map uses: J^-1 (n = m, by ``square_inverse``), else J^#."""
        if self.setpoint_map is None:
            return square_inverse(jacobian)
        return self.setpoint_map.inverse(jacobian)

    def setpoints(self, x_d: np.ndarray, dx_d: np.ndarray):
        """q_d = f^-1(x_d) and q_d' = J^-1(q_d) x_d', with the kinematics at q_d.

        Redundant arms: q_d(x_d) with the posture task, q_d' = J^#(q_d) x_d' (loops/setpoint.py).
        """
        if self.twin is not None:  # fast/: the tested twin of the code below
            return self.twin.setpoints(x_d, dx_d)
        if self.setpoint_map is not None:
            return self.setpoint_map.setpoints(x_d, dx_d)
        q_d = self.model.inverse_kinematics(x_d, elbow=self.elbow)
        dq_d = small.solve(self.model.kinematics(q_d).jacobian, dx_d)
        return q_d, dq_d

    def joint_damping(self, mass: np.ndarray) -> np.ndarray:
        """D of (25): given, or double diagonalization against M(q)."""
        if self.d is not None:
            return self.d
        return double_diagonalization_damping(mass, self.p, self.damping_ratio)

    def plant(self, q, dq, q_d, dq_d, f_ext):
        """Joint accelerations (4) under (25), and the measured base wrench F_b (5).

        The plant runs ``plant_model`` where one is given; the PD's gravity compensation and
        damping design always use the controller's ``model``. Returns (ddq (n,), f_b (m,)).
        """
        if self.plant_twin is not None:  # fast/: the tested twin of the code below
            ddq, f_b = self.plant_twin.plant(q, dq, q_d, dq_d, f_ext)
            return ddq, self.sensor_reading(f_b)
        plant = self.plant_model or self.model
        kin, dyn = plant.terms(q, dq)
        controller = dyn if self.plant_model is None else self.model.dynamics(q, dq)
        return self._response(plant, q, kin, dyn, self._pd_torque(controller, q, dq, q_d, dq_d),
                              f_ext)

    def plant_at(self, q, dq):
        """(``plant`` at a fixed (q, q') as a function of (q_d, q_d', f_ext) -> (q'', F_b),
        the pose f(q) (m,)): a sampled controller reads F_b under the old set-point, and the
        plant then moves from the same state under the new one; a twin computes the terms
        at (q, q') once for all three."""
        at = getattr(self.plant_twin, "plant_at", None)
        if at is None:
            return (lambda q_d, dq_d, f_ext: self.plant(q, dq, q_d, dq_d, f_ext),
                    self.model.kinematics(q).x)
        plant, pose = at(q, dq)  # fast/: the tested twin of the code above

        def response(q_d, dq_d, f_ext):
            ddq, f_b = plant(q_d, dq_d, f_ext)
            return ddq, self.sensor_reading(f_b)
        return response, pose

    def held_accelerations(self, q_d, dq_d, f_ext):
        """q'' of (4) under (25) toward a held set-point (q_d, q_d') under a held load, as a
        function of y = (q, q') (2n,) returning (n,): the plant between a sampled
        controller's instants."""
        held = getattr(self.plant_twin, "held_accelerations", None)
        if held is not None:  # fast/: the tested twin of the code below
            return held(q_d, dq_d, f_ext)
        n = self.n
        return lambda y: self.plant(y[:n], y[n:], q_d, dq_d, f_ext)[0]

    def sensor_reading(self, f_b: np.ndarray) -> np.ndarray:
        """What the sensor reads of the base wrench F_b (m,): F_b itself, or through the
        case's SensorCalibration."""
        return f_b if self.calibration is None else self.calibration.read(f_b)

    @property
    def has_model_error(self) -> bool:
        """The plant or its sensor differ from what the controller assumes."""
        return (self.plant_model is not None or self.calibration is not None
                or self.pd_scale != 1.0)

    def at_share(self, share: float) -> "CartesianLoop":
        """This loop with ``share`` in [0, 1] of its model error: the plant (plant_path) and
        the sensor's calibration that share of the way from the controller's model."""
        plant = self.plant_path(share) if self.plant_path is not None else (
            self.plant_model if share > 0 else None)
        calibration = None if self.calibration is None else self.calibration.scaled(share)
        return replace(self, plant_model=plant, calibration=calibration,
                       pd_scale=1.0 + share * (self.pd_scale - 1.0))

    def joint_torque(self, q, dq, q_d, dq_d) -> np.ndarray:
        """The PD (25) with gravity compensation, from the controller's model, shape (n,)."""
        if getattr(self.twin, "joint_torque", None) is not None:  # fast/: the tested twin
            return self.twin.joint_torque(q, dq, q_d, dq_d)
        return self._pd_torque(self.model.dynamics(q, dq), q, dq, q_d, dq_d)

    def plant_under_torque(self, q, dq, tau, f_ext):
        """(q'' (n,), F_b (m,)) of the plant under a given joint torque (a sampled PD)."""
        plant = self.plant_model or self.model
        kin, dyn = plant.terms(q, dq)
        return self._response(plant, q, kin, dyn, tau, f_ext)

    def _pd_torque(self, controller_dynamics, q, dq, q_d, dq_d) -> np.ndarray:
        return (self.pd_scale * (self.p @ (q_d - q) + self.joint_damping(
            controller_dynamics.mass) @ (dq_d - dq)) + controller_dynamics.gravity)

    def _response(self, plant, q, kin, dyn, tau, f_ext):
        """(q'', F_b) of (4) and (5) for the plant's terms under the joint torque ``tau``."""
        tau_b, tau_m = self._external(plant, q, kin, f_ext)
        ddq = small.solve(dyn.mass, tau + tau_m - dyn.bias - dyn.gravity)
        return ddq, self.sensor_reading(base_wrench_from_terms(dyn, ddq, tau_b))

    def joint_gravity_jacobian(self, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
        """dg/dq (n, n) of the controller's model, by central differences."""
        zero = np.zeros(self.n)
        columns = [(self.model.dynamics(q + step * e, zero).gravity
                    - self.model.dynamics(q - step * e, zero).gravity) / (2 * step)
                   for e in np.eye(self.n)]
        return np.column_stack(columns)

    def _external(self, model, q, kin, f_ext):
        if not np.any(f_ext):
            return np.zeros(self.m), np.zeros(self.n)
        if self.contact is None:
            return kin.base_jacobian.T @ f_ext, kin.jacobian.T @ f_ext
        return model.external_torques(q, f_ext, self.contact)

    def stiffness_term(self, x_d: np.ndarray, q_d: np.ndarray, jacobian: np.ndarray):
        """K_d (x_d - x_0) for (24); K_d (f(q^(q_d, x_0)) - x_0) for (28)."""
        k, x0 = self.impedance.stiffness, self.x0
        if self.variant == "basic":
            return k @ (x_d - x0)
        if self.solver == "first-order":
            return k @ (x_d - x0 + jacobian @ self.first_order_offset(x_d, jacobian))
        return k @ (self.model.kinematics(self.exact_q_hat(q_d)).x - x0)

    def first_order_offset(self, x_d: np.ndarray, jacobian: np.ndarray) -> np.ndarray:
        """q^ - q_d from (27) linearized about q_d: (P - J^T K_d J)^-1 J^T K_d (x_d - x_0)."""
        jk = jacobian.T @ self.impedance.stiffness
        return small.solve(self.p - jk @ jacobian, jk @ (x_d - self.x0))

    def exact_q_hat(self, q_d: np.ndarray) -> np.ndarray:
        """q^ solving (27) P (q_d - q^) = -J^T(q^) K_d (f(q^) - x_0), by Newton iteration.

        The iteration matrix P - J^T K_d J drops the second derivatives of f; the residual is
        exact, so the fixed point is the exact solution. Raises ConfigurationError when it
        does not converge (J^T K_d J < P is violated, or the offset is too large).
        """
        k, x0 = self.impedance.stiffness, self.x0
        q_hat = q_d.copy()
        for _ in range(EXACT_MAX_ITERATIONS):
            kin = self.model.kinematics(q_hat)
            residual = self.p @ (q_d - q_hat) + kin.jacobian.T @ k @ (kin.x - x0)
            if np.max(np.abs(residual)) < EXACT_TOLERANCE * max(1.0, np.abs(self.p).max()):
                return q_hat
            step = np.linalg.solve(self.p - kin.jacobian.T @ k @ kin.jacobian, residual)
            q_hat = q_hat + step
        raise ConfigurationError(
            f"(27) did not converge in {EXACT_MAX_ITERATIONS} Newton steps at q_d = "
            f"{np.round(q_d, 6).tolist()}: is J^T K_d J < P?", key="impedance.stiffness")

    def admittance(self, x_d, dx_d, q_d, dq_d, f_b):
        """x_d'' from (24) or (28), every term at (q_d, q_d') as the paper writes it."""
        if self.twin is not None:  # fast/: the tested twin of the code below
            return self.twin.admittance(x_d, dx_d, q_d, dq_d, f_b)
        kin, dyn = self.model.terms(q_d, dq_d)
        jb_inv_t = small.inv(kin.base_jacobian).T
        coupling = dyn.coupling @ self.setpoint_inverse(kin.jacobian, small.inv)  # M_c J^-1
        mu1_dx = dyn.base_bias - coupling @ kin.jdot_qdot  # mu_1 x_d' = C_1 q_d' - Lambda_c J' q_d'
        imp = self.impedance
        inertia = imp.inertia - jb_inv_t @ coupling
        rhs = (jb_inv_t @ (f_b + dyn.base_gravity + mu1_dx) - imp.damping @ dx_d
               - self.stiffness_term(x_d, q_d, kin.jacobian))
        return small.solve(inertia, rhs)

    def rhs(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """z' of the closed loop under the wrench ``f_ext`` (m,) at the tip or the contact."""
        if self.twin is not None:  # fast/: the tested twin of the code below
            return self.twin.rhs(t, z, f_ext)
        q, dq, x_d, dx_d = self.split(z)
        q_d, dq_d = self.setpoints(x_d, dx_d)
        ddq, f_b = self.plant(q, dq, q_d, dq_d, f_ext)
        ddx_d = self.admittance(x_d, dx_d, q_d, dq_d, f_b)
        return np.concatenate([dq, ddq, dx_d, ddx_d])

    def linearize(self, z: np.ndarray, f_ext: np.ndarray, step: float = 1e-6):
        """(A, B) of the rhs at (z, f_ext) by central differences; A (N, N), B (N, m)."""
        return central_differences(self.rhs, z, f_ext, step)

    def wrench_maps(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """d tau_ext,b / dF (m, m) and d tau_ext,m / dF (n, m) of (2) at the tip or contact."""
        if self.contact is None:
            kin = self.model.kinematics(q)
            return kin.base_jacobian.T, kin.jacobian.T
        pairs = [self.model.external_torques(q, e, self.contact) for e in np.eye(self.m)]
        return (np.column_stack([b for b, _ in pairs]), np.column_stack([t for _, t in pairs]))

    def admittance_stiffness_at_rest(self, jacobian: np.ndarray) -> np.ndarray:
        """d(stiffness term)/dx_d at x_d = x_0: K_d for (24); K_d J (P - J^T K_d J)^-1 P J^-1
        for (28), which both solvers of (27) share to first order."""
        k = self.impedance.stiffness
        if self.variant == "basic":
            return k
        if self.redundant:
            # the same slope, written without J^-1: K_d (I + J (P - J^T K_d J)^-1 J^T K_d)
            jk = jacobian.T @ k
            return k @ (np.eye(self.m) + jacobian @ np.linalg.solve(self.p - jk @ jacobian, jk))
        inner = np.linalg.solve(self.p - jacobian.T @ k @ jacobian, self.p)
        return k @ jacobian @ inner @ np.linalg.inv(jacobian)

    def rest_blocks(self) -> "RestBlocks":
        """The pieces of the linearization at the unloaded equilibrium (see linearize_at_rest).

        Rows act on the state deviation (dq, dq', dx_d, dx_d') and on the load dF.
        """
        n, m, q0 = self.n, self.m, self.q0
        kin, dyn = self.model.terms(q0, np.zeros(n))
        j_inv = self.setpoint_inverse(kin.jacobian)  # J^-1, or J^# of a redundant arm
        mass_inv = np.linalg.inv(dyn.mass)
        damping = self.joint_damping(dyn.mass)
        g_b = self.model.base_gravity_jacobian(q0)
        t_b, t_m = self.wrench_maps(q0)
        ddq = mass_inv @ np.hstack([-self.p, -damping, self.p @ j_inv, damping @ j_inv])
        ddq_f = mass_inv @ t_m
        zeros = np.zeros((m, n))
        measured = -dyn.coupling @ ddq + np.hstack([-g_b, zeros, np.zeros((m, 2 * m))])
        jb_inv_t = np.linalg.inv(kin.base_jacobian.T)
        return RestBlocks(
            ddq=ddq, ddq_f=ddq_f, base_wrench=measured, base_wrench_f=t_b - dyn.coupling @ ddq_f,
            setpoint_gravity=g_b @ j_inv, jb_inv_t=jb_inv_t,
            inertia=self.impedance.inertia - jb_inv_t @ dyn.coupling @ j_inv,
            stiffness=self.admittance_stiffness_at_rest(kin.jacobian),
            damping=self.impedance.damping)

    def linearize_at_rest(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) at the unloaded equilibrium, derived in closed form.

        At rest every velocity-quadratic term (C q', C_1 q', mu_1) and every term multiplying
        F_b + g_b = 0 has zero derivative, and the PD's gravity compensation cancels g:
          M dq'' = P (J^-1 dx_d - dq) + D (J^-1 dx_d' - dq') + T_m dF
          dF_b = T_b dF - M_c dq'' - G_b dq
          (Lambda_d - J_b^-T Lambda_c) dx_d'' = J_b^-T (dF_b + G_b J^-1 dx_d) - D_d dx_d' - K_s dx_d
        the Cartesian analogue of (14)-(15), with G_b = dg_b/dq and K_s the stiffness term's slope.
        """
        return self.state_matrices(self.rest_blocks())

    def state_matrices(self, blocks: "RestBlocks") -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of the linearization at rest assembled from its RestBlocks (an environment
        folds into the blocks: loops/environment.py)."""
        n, m = self.n, self.m
        size = 2 * n + 2 * m
        own = np.zeros((m, size))
        own[:, 2 * n:2 * n + m] = blocks.jb_inv_t @ blocks.setpoint_gravity - blocks.stiffness
        own[:, 2 * n + m:] = -blocks.damping
        ddx_d = np.linalg.solve(blocks.inertia, blocks.jb_inv_t @ blocks.base_wrench + own)
        ddx_d_f = np.linalg.solve(blocks.inertia, blocks.jb_inv_t @ blocks.base_wrench_f)
        a = np.zeros((size, size))
        a[:n, n:2 * n] = np.eye(n)
        a[n:2 * n] = blocks.ddq
        a[2 * n:2 * n + m, 2 * n + m:] = np.eye(m)
        a[2 * n + m:] = ddx_d
        b = np.vstack([np.zeros((n, m)), blocks.ddq_f, np.zeros((m, m)), ddx_d_f])
        return a, b

    def equilibrium(self, f_ext: np.ndarray, step_tolerance: float = 1e-12,
                    max_iterations: int = 30) -> np.ndarray:
        """The static equilibrium state under a constant wrench.

        Unknowns (q, x_d) with all velocities zero; the equations are q'' = 0 and x_d'' = 0 of
        the full nonlinear loop, i.e. P (q_d - q) + tau_ext,m = 0 and the static admittance.
        First Broyden's method from the rest linearization's prediction (``_secant``: about
        2 (n + m) + 10 loop evaluations); where it does not converge, continuation: first,
        where the plant or its sensor differ from the model, in the model error (from plant =
        model, whose unloaded equilibrium is the rest state, to the case's plant, unloaded;
        ``at_share``), then in the load, ramped from zero (``_continue``: the whole way first;
        a fraction that fails is cut in four, one that succeeds doubles the next increment),
        each Newton solve (``_solve``: full steps, damped where they fail) starting from the
        last equilibrium. Returns the state z (2 n + 2 m,). Raises ConfigurationError only when
        a continuation itself fails, naming which one and the fraction of the way it reached:
        it reached.
        """
        f_ext = np.asarray(f_ext, dtype=float)
        try:
            return self._secant(f_ext, step_tolerance)
        except (FtsError, np.linalg.LinAlgError, FloatingPointError):
            return self.continuation(f_ext, step_tolerance, max_iterations)

    def continuation(self, f_ext: np.ndarray, step_tolerance: float = 1e-12,
                     max_iterations: int = 30) -> np.ndarray:
        """The equilibrium by continuation alone (see ``equilibrium``): in the model error,
        then in the load."""
        f_ext = np.asarray(f_ext, dtype=float)
        z = self.unloaded_root(step_tolerance, max_iterations) if self.has_model_error \
            else self.rest_state()
        return _continue(lambda share, start: self._solve(
            start, share * f_ext, step_tolerance, max_iterations), z,
            lambda reached, step, err: (
                f"no equilibrium found under the load {f_ext.tolist()}: the load continuation "
                f"stopped at {reached:.4g} of the load (a further {step:.2g} of it failed: "
                f"{err})"))

    def unloaded_root(self, step_tolerance: float = 1e-12, max_iterations: int = 30):
        """The unloaded equilibrium by the model-error homotopy, from plant = model (the rest
        state) along ``at_share`` to this loop; found once (``error_root`` keeps the root, or
        the failure, which is raised again)."""
        if "z" not in self.error_root:
            try:
                self.error_root["z"] = _continue(
                    lambda share, start: self.at_share(share).homotopy_step(
                        start, step_tolerance, max_iterations), self.rest_state(),
                    lambda reached, step, err: (
                        "no unloaded equilibrium found for the plant unlike the model: the "
                        "model-error continuation (from plant = model to the case's [plant] "
                        f"and [sensor]) stopped at {reached:.4g} of the error (a further "
                        f"{step:.2g} of it failed: {err})"))
            except ConfigurationError as err:
                self.error_root["z"] = err
        root = self.error_root["z"]
        if isinstance(root, ConfigurationError):
            raise ConfigurationError(str(root)) from None
        return root.copy()

    def homotopy_step(self, start: np.ndarray, step_tolerance: float,
                      max_iterations: int) -> np.ndarray:
        """The unloaded equilibrium from the last one of the model-error homotopy: Broyden
        (one Jacobian), where it fails Newton (``_solve``)."""
        zeros = np.zeros(self.m)
        try:
            return self.broyden(start, zeros, step_tolerance)
        except (FtsError, np.linalg.LinAlgError, FloatingPointError):
            return self._solve(start, zeros, step_tolerance, max_iterations)

    def _secant(self, f_ext: np.ndarray, step_tolerance: float) -> np.ndarray:
        """The equilibrium near the rest linearization's prediction, by Broyden's method.

        z_1 = rest - J_0^-1 r(rest) with J_0 the static equations' Jacobian at rest in closed
        form (linearize_at_rest); at z_1 the Jacobian J_1 by central differences over the
        positions (q, x_d) (the load's geometric stiffness, which J_0 lacks); then steps
        z <- z - H r(z) with H ~ J^-1 updated by Broyden's rank-one secant formula, until the
        step is below ``step_tolerance`` (superlinear: 5-10 steps on the presets). Raises
        ConfigurationError (the caller's continuation takes over) after SECANT_MAX_ITERATIONS
        steps, or when the root wanders from z_1 by more than z_1 from rest.
        """
        n, m = self.n, self.m
        positions = np.r_[0:n, 2 * n:2 * n + m]
        accelerations = np.r_[n:2 * n, 2 * n + m:2 * n + 2 * m]
        a, _ = self.linearize_at_rest()
        rest = self.rest_state()
        z = rest.copy()
        z[positions] -= np.linalg.solve(a[np.ix_(accelerations, positions)],
                                        self.rhs(0.0, rest, f_ext)[accelerations])
        return self.broyden(z, f_ext, step_tolerance, float(np.max(np.abs(z - rest))))

    def broyden(self, z: np.ndarray, f_ext: np.ndarray, step_tolerance: float,
                reach: float = np.inf) -> np.ndarray:
        """The equilibrium near ``z`` by Broyden's method: the Jacobian by central differences
        over the positions (q, x_d) at ``z``, then rank-one secant updates of its inverse
        (see ``_secant``). ConfigurationError after SECANT_MAX_ITERATIONS steps, or when the
        root wanders from ``z`` by more than ``reach``."""
        n, m = self.n, self.m
        positions = np.r_[0:n, 2 * n:2 * n + m]
        accelerations = np.r_[n:2 * n, 2 * n + m:2 * n + 2 * m]
        predicted = z.copy()
        inverse = np.linalg.inv(
            state_jacobian(self.rhs, z, f_ext, SECANT_FD_STEP, positions)[accelerations])
        residual = self.rhs(0.0, z, f_ext)[accelerations]
        for _ in range(SECANT_MAX_ITERATIONS):
            step = inverse @ residual
            z = z.copy()
            z[positions] -= step
            if not np.max(np.abs(z - predicted)) <= reach:  # also NaN
                break
            if np.max(np.abs(step)) < step_tolerance:
                return z
            new = self.rhs(0.0, z, f_ext)[accelerations]
            change = inverse @ (new - residual)  # Broyden: H += (dz - H dr) dz^T H / dz^T H dr
            scale = float(-step @ change)
            if not np.all(np.isfinite(new)) or scale == 0.0:
                break
            inverse += np.outer(-step - change, -step @ inverse) / scale
            residual = new
        raise ConfigurationError("the secant iteration from the rest linearization's "
                                 "prediction did not converge under this load")

    def _solve(self, z, f_ext, step_tolerance, max_iterations) -> np.ndarray:
        """Newton's method from ``z`` with full steps, then, where that fails, damped."""
        try:
            return self._newton(z, f_ext, step_tolerance, max_iterations, damped=False)
        except (FtsError, np.linalg.LinAlgError):
            return self._newton(z, f_ext, step_tolerance, max_iterations, damped=True)

    def _newton(self, z: np.ndarray, f_ext: np.ndarray, step_tolerance: float,
                max_iterations: int, damped: bool) -> np.ndarray:
        """Newton on the static equations from ``z``, damped by ``_damped_step`` or not."""
        n, m = self.n, self.m
        positions = np.r_[0:n, 2 * n:2 * n + m]
        accelerations = np.r_[n:2 * n, 2 * n + m:2 * n + 2 * m]
        residual = self.rhs(0.0, z, f_ext)[accelerations]
        for _ in range(max_iterations):
            jacobian = state_jacobian(self.rhs, z, f_ext, 1e-6, positions)[accelerations]
            step = np.linalg.solve(jacobian, residual)
            if np.max(np.abs(step)) < step_tolerance:
                z = z.copy()
                z[positions] -= step
                return z
            if damped:
                z, residual = self._damped_step(z, f_ext, positions, accelerations,
                                                jacobian, step)
            else:
                z = z.copy()
                z[positions] -= step
                residual = self.rhs(0.0, z, f_ext)[accelerations]
        raise ConfigurationError(f"no equilibrium found under the load {f_ext.tolist()} "
                                 f"within {max_iterations} Newton steps")

    def _damped_step(self, z, f_ext, positions, accelerations, jacobian, step):
        """The first of lambda = 1, 1/2, 1/4, ... whose step passes the natural monotonicity
        test (Deuflhard): the simplified Newton correction J^-1 r(z - lambda step), with
        this iteration's J, is shorter than (1 - lambda/4) |step|. The test is affine
        invariant, so the mixed units of q'' and x_d'' do not matter. A step that leaves
        the workspace (the inverse kinematics fails) is halved too."""
        scale, size = 1.0, np.linalg.norm(step)
        for _ in range(NEWTON_HALVINGS):
            trial = z.copy()
            trial[positions] -= scale * step
            try:
                new = self.rhs(0.0, trial, f_ext)[accelerations]
                correction = np.linalg.norm(np.linalg.solve(jacobian, new))
            except FtsError:
                correction = np.inf
            if correction <= (1.0 - scale / 4.0) * size or scale * size < 1e-10:
                return trial, new
            scale /= 2.0
        raise ConfigurationError("a Newton step passed no monotonicity test in "
                                 f"{NEWTON_HALVINGS} halvings")

    def pose(self, z: np.ndarray) -> np.ndarray:
        """End-effector pose f(q) of a state, shape (m,)."""
        return self.model.kinematics(self.split(z)[0]).x

    def setpoint(self, z: np.ndarray) -> np.ndarray:
        """The admittance's x_d of a state, shape (m,)."""
        return self.split(z)[2]

    def measured_wrench(self, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """F_b (m,) the sensor reads in state z under the wrench f_ext."""
        if self.twin is not None:  # fast/: the tested twin of the code below
            return self.twin.measured_wrench(z, f_ext)
        q, dq, x_d, dx_d = self.split(z)
        q_d, dq_d = self.setpoints(x_d, dx_d)
        return self.plant(q, dq, q_d, dq_d, f_ext)[1]
