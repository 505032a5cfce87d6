"""A robot from a URDF file through Pinocchio, on a 6-axis base force/torque sensor.

The URDF's root body becomes a free-flyer, placed so that the ``base_link`` frame is the world
frame; with the base at rest, Pinocchio's own algorithms give every term of (1)-(6):
- crba: M (joint block) and M_c (free-flyer rows), nonLinearEffects - gravity: C q' and C_1 q',
  computeGeneralizedGravity: g and g_b, computeGeneralizedGravityDerivatives: dg_b/dq;
- the free-flyer rows are the wrench that holds the root, about the root origin in its own
  axes; they are moved to the sensor frame (``sensor_frame``, default the base link) with the
  dual adjoint X^T, X = Ad(root -> sensor). F_b = tau_ext,b - M_c q'' - C_1 q' - g_b, (5).

Task coordinates x (the paper's f(q)):
- ``task = "spatial"``: x = (p, r), p the end-effector origin in the base frame and
  r = log(R(q) R(q0)^T), the rotation vector of the end effector's rotation away from its
  orientation at q0, in base axes. r is zero at x_0, and its conjugate moment is the physical
  moment in base axes there (to first order in the rotation), so a diagonal rotational K_d is
  an isotropic rotational spring at x_0. J = dx/dq = blockdiag(I, Jlog3(R R0^T) R R0^T ^T ...)
  applied to the frame Jacobian (LOCAL_WORLD_ALIGNED), J_b likewise on the free-flyer columns.
- ``task = "planar"``: x = (p_x, p_y, phi_z) and the base wrench (f_x, f_y, m_z), the paper's
  planar arm when the URDF's joints turn about z and gravity lies in the x-y plane.
- ``task = "position"``: x = p, a 3-D force at the tip, the orientation left free (any arm of
  3 or more joints; more go through the null-space task), and the base wrench's force rows
  (f_x, f_y, f_z), dual to the base's translation (J_b = the tip's velocity per base
  translation). A force anywhere on the arm reaches the sensor's force rows whole, so the force
  estimate does not tell the tip from the body; the moment rows are not read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from fts_analysis.case.sections import TASKS, Contact, FrameContact
from fts_analysis.errors import CaseError, ConfigurationError
from fts_analysis.models.base import Dynamics, Kinematics, base_wrench_from_terms
from fts_analysis.models.urdf_check import (
    check_mass_matrix,
    check_urdf_file,
    check_urdf_text,
    massless_links,
)
from fts_analysis.models.urdf_source import (
    frame_id,
    prepared_xml,
    reduced_model,
    resolve_uri,
    resolved_locks,
)
from fts_analysis.models.xacro_source import expand_xacro, is_xacro
from fts_analysis.numerics import small

SPATIAL_AXES = TASKS["spatial"]
PLANAR_AXES = TASKS["planar"]
PLANAR_ROWS = [0, 1, 5]  # (v_x, v_y, w_z) of a twist, (f_x, f_y, m_z) of a wrench
POSITION_ROWS = [0, 1, 2]  # (v_x, v_y, v_z) of a twist, (f_x, f_y, f_z) of a wrench
TASK_ROWS = {"spatial": list(range(6)), "planar": PLANAR_ROWS, "position": POSITION_ROWS}
IK_TOLERANCE = 1e-12  # [m, rad]
IK_MAX_ITERATIONS = 60
IK_MAX_STEP = 0.5  # [rad]: a larger Newton step means a near-singular J; damp it instead


@dataclass(eq=False)
class UrdfWorkspace:
    """The mutable part of a UrdfArm, as Pinocchio keeps ``Data`` beside its constant ``Model``:
    the data its algorithms write, the preallocated configuration (7 + n,) with the root's
    placement, velocity and acceleration buffers (n + 6,), the task-map buffer (6, 6), and
    ``solved``: (q, Kinematics) of the last inverse kinematics, a warm start only (never read
    for a q it was not computed at). fast/urdf.py works on the same workspace."""

    data: object
    config: np.ndarray
    velocity: np.ndarray
    zero_acceleration: np.ndarray
    task_matrix: np.ndarray
    solved: tuple | None = None


@dataclass(eq=False)
class UrdfArm:
    """An arm from URDF on a base sensor (n >= m joints); build it with ``load_urdf_arm``.

    Attributes
    ----------
    n_joints : int
    task_dim : int (6 spatial, 3 planar or position)
    axes : tuple of task-axis names
    sensor_dual : ndarray (6, 6) or None
        X^T, wrenches of the root -> the sensor's axes and origin (None: the sensor at the root)
    rotation_ref_t, phi_ref : the end effector's rotation (3, 3, transposed) and planar angle
        [rad] at ``q_ref``, the origins of the task's orientation coordinates
    workspace : UrdfWorkspace
        What Pinocchio's algorithms write; everything else is constant after construction.
    """

    kind = "urdf"

    model: object
    end_effector: int
    sensor_adjoint: np.ndarray  # X (6, 6): twist in sensor axes -> twist of the root
    root_placement: np.ndarray  # free-flyer configuration (7,) that puts base_link at the origin
    task: str
    q_ref: np.ndarray
    n_joints: int = field(init=False)
    task_dim: int = field(init=False)
    axes: tuple = field(init=False)

    def __post_init__(self) -> None:
        import pinocchio as pin  # heavy (about 0.2 s); loaded only for URDF cases

        self._pin = pin
        self.n_joints = self.model.nv - 6
        self.task_dim = len(TASK_ROWS[self.task])
        self.axes = TASKS[self.task]
        self._wrench_rows = slice(None) if self.task == "spatial" else TASK_ROWS[self.task]
        self.sensor_dual = (None if np.allclose(self.sensor_adjoint, np.eye(6))
                            else self.sensor_adjoint.T)
        self.workspace = UrdfWorkspace(self.model.createData(), np.concatenate(
            [self.root_placement, np.zeros(self.n_joints)]), np.zeros(self.model.nv),
            np.zeros(self.model.nv), np.eye(6))
        rotation = self._frame_rotation(np.asarray(self.q_ref, dtype=float))
        self.rotation_ref_t = rotation.T.copy()
        self.phi_ref = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
        self._floating_map = self.base_map()  # constant: floating_terms runs it per call
        full = pin.crba(self.model, self.workspace.data, self.workspace.config)
        if not np.allclose(full, full.T):  # Pinocchio < 3 fills only the upper triangle
            raise ConfigurationError("this Pinocchio returns a triangular mass matrix; "
                                     "fts-analyze needs pin >= 3")

    def _configuration(self, q: np.ndarray) -> np.ndarray:
        self.workspace.config[7:] = q
        return self.workspace.config

    def _frame_rotation(self, q: np.ndarray) -> np.ndarray:
        self._pin.framesForwardKinematics(self.model, self.workspace.data, self._configuration(q))
        return self.workspace.data.oMf[self.end_effector].rotation.copy()

    def _to_sensor(self, wrench_rows: np.ndarray) -> np.ndarray:
        """Rows of root wrenches (6, ...) -> sensor axes and origin, task rows.

        With the sensor at the root and a spatial task this is ``wrench_rows`` itself: pass
        arrays of your own, not views of Pinocchio's data.
        """
        moved = wrench_rows if self.sensor_dual is None else self.sensor_dual @ wrench_rows
        return moved[self._wrench_rows] if self.task != "spatial" else moved

    # -- task coordinates --------------------------------------------------------------------
    def kinematics(self, q: np.ndarray, dq: np.ndarray | None = None) -> Kinematics:
        """x = f(q), J, J_b and J' q' (zero without dq)."""
        if (dq is None and self.workspace.solved is not None
                and np.array_equal(q, self.workspace.solved[0])):
            return self.workspace.solved[1]  # the inverse kinematics' last evaluation, at this q
        pin, model, data = self._pin, self.model, self.workspace.data
        config = self._configuration(q)
        pin.computeJointJacobians(model, data, config)
        pin.updateFramePlacement(model, data, self.end_effector)
        return self._kinematics_from_data(dq)

    def _kinematics_from_data(self, dq) -> Kinematics:
        """Kinematics from a data whose joint Jacobians and end-effector frame are current."""
        pin, data = self._pin, self.workspace.data
        frame = pin.getFrameJacobian(self.model, data, self.end_effector, pin.LOCAL_WORLD_ALIGNED)
        placement = data.oMf[self.end_effector]
        rotation, translation = placement.rotation, placement.translation
        moving = dq is not None and dq.any()
        if self.task == "planar":
            phi = np.arctan2(rotation[1, 0], rotation[0, 0])
            phi = self.phi_ref + (phi - self.phi_ref + np.pi) % (2 * np.pi) - np.pi
            x = np.array([translation[0], translation[1], phi])
            mapped = frame[PLANAR_ROWS]
            jdot_qdot = self._acceleration(dq)[PLANAR_ROWS] if moving else np.zeros(3)
        elif self.task == "position":
            x = translation.copy()
            mapped = frame[POSITION_ROWS]
            jdot_qdot = self._acceleration(dq)[POSITION_ROWS] if moving else np.zeros(3)
        else:
            relative = rotation @ self.rotation_ref_t
            r = pin.log3(relative)
            x = np.concatenate((translation, r))
            task_matrix = self.workspace.task_matrix
            task_matrix[3:, 3:] = pin.Jlog3(relative) @ relative.T
            mapped = task_matrix @ frame
            jdot_qdot = np.zeros(6)
            if moving:
                jdot_qdot = task_matrix @ self._acceleration(dq)
                jdot_qdot[3:] += _inverse_left_jacobian_rate(r, frame[3:, 6:] @ dq,
                                                             task_matrix[3:, 3:])
        base = mapped[:, :6] if self.sensor_dual is None else mapped[:, :6] @ self.sensor_adjoint
        if self.task != "spatial":
            base = base[:, self._wrench_rows]
        return Kinematics(x, mapped[:, 6:], base, jdot_qdot)  # views of fresh arrays

    def frame_jacobian(self, q: np.ndarray) -> np.ndarray:
        """The end effector's frame Jacobian (6, n) over the joints, base axes (linear rows,
        then angular), whatever the task."""
        pin, model, data = self._pin, self.model, self.workspace.data
        pin.computeJointJacobians(model, data, self._configuration(q))
        pin.updateFramePlacement(model, data, self.end_effector)
        return pin.getFrameJacobian(model, data, self.end_effector,
                                    pin.LOCAL_WORLD_ALIGNED)[:, 6:].copy()

    def _acceleration(self, dq) -> np.ndarray:
        """The end effector's classical acceleration (6,) at q'' = 0, base axes.

        With the rotation vector, J' q' = T a + (A' w) in its rotation rows, A = Jl^-1(r) the
        inverse left Jacobian of SO(3) and A' w in closed form (_inverse_left_jacobian_rate).
        """
        pin, model, data = self._pin, self.model, self.workspace.data
        self.workspace.velocity[6:] = dq
        pin.forwardKinematics(model, data, self.workspace.config, self.workspace.velocity,
                              self.workspace.zero_acceleration)
        return pin.getFrameClassicalAcceleration(model, data, self.end_effector,
                                                 pin.LOCAL_WORLD_ALIGNED).vector

    # -- dynamics ------------------------------------------------------------------------------
    def terms(self, q: np.ndarray, dq: np.ndarray) -> tuple[Kinematics, Dynamics]:
        """Kinematics and every floating-base term at (q, q'), base at rest."""
        pin, model, data = self._pin, self.model, self.workspace.data
        config, velocity = self.workspace.config, self.workspace.velocity
        config[7:], velocity[6:] = q, dq
        pin.computeAllTerms(model, data, config, velocity)  # M (full), nle, J
        pin.updateFramePlacement(model, data, self.end_effector)
        # one fresh copy each of M, g and C q' + C_1 q'; the terms are views into them
        gravity = pin.computeGeneralizedGravity(model, data, config).copy()
        mass, bias = data.M.copy(), data.nle - gravity
        dynamics = Dynamics(mass[6:, 6:], self._to_sensor(mass[:6, 6:]), bias[6:],
                            self._to_sensor(bias[:6]), gravity[6:], self._to_sensor(gravity[:6]))
        return self._kinematics_from_data(dq), dynamics

    def base_map(self) -> np.ndarray:
        """T (6 + n, k + n): free-base coordinates (sensor twist in the task's wrench rows,
        joints) to Pinocchio's (root twist, joints)."""
        sensor_rows = np.eye(6)[:, self._wrench_rows] if self.task != "spatial" else np.eye(6)
        t = np.zeros((6 + self.n_joints, sensor_rows.shape[1] + self.n_joints))
        t[:6, :sensor_rows.shape[1]] = self.sensor_adjoint @ sensor_rows
        t[6:, sensor_rows.shape[1]:] = np.eye(self.n_joints)
        return t

    def floating_terms(self, base: np.ndarray, dbase: np.ndarray, q: np.ndarray,
                       dq: np.ndarray):
        """Mass matrix, bias (C v + g) and gravity of the arm with its base free, in the
        coordinates of ``base_map`` (the base displaced by the small sensor twist ``base``).

        Returns (M (k+n, k+n), nle (k+n,), g (k+n,)).
        """
        pin, model, data = self._pin, self.model, self.workspace.data
        t = self._floating_map
        displacement = t @ np.concatenate([base, np.zeros(self.n_joints)])
        config = pin.integrate(model, self._configuration(q), displacement)
        velocity = t @ np.concatenate([dbase, dq])
        mass = pin.crba(model, data, config)
        nle = pin.nonLinearEffects(model, data, config, velocity)
        gravity = pin.computeGeneralizedGravity(model, data, config)
        return t.T @ mass @ t, t.T @ nle, t.T @ gravity

    def dynamics(self, q: np.ndarray, dq: np.ndarray) -> Dynamics:
        return self.terms(q, dq)[1]

    def base_gravity_jacobian(self, q: np.ndarray) -> np.ndarray:
        """dg_b/dq (m, n), from Pinocchio's gravity derivatives."""
        derivative = self._pin.computeGeneralizedGravityDerivatives(
            self.model, self.workspace.data, self._configuration(q))
        return self._to_sensor(derivative[:6, 6:].copy())

    def external_torques(self, q: np.ndarray, f_ext: np.ndarray, contact=None):
        """(tau_ext,b (m,), tau_ext,m (n,)) of (2) for a wrench at the tip or a FrameContact.

        At the tip ``f_ext`` is in task coordinates (J_b^T F, J^T F). At a contact it is the
        physical force and moment in base axes (planar: f_x, f_y, m_z) at the contact point.
        """
        if contact is None:
            kin = self.kinematics(q)
            return kin.base_jacobian.T @ f_ext, kin.jacobian.T @ f_ext
        generalized = self.contact_torques(q, f_ext, contact)
        return self._to_sensor(generalized[:6]), generalized[6:]

    def contact_torques(self, q: np.ndarray, f_ext: np.ndarray, contact) -> np.ndarray:
        """J_c^T F (6 + n,) of a wrench at a contact: the root's rows (about the root origin,
        in its axes) then the joints'; ``f_ext`` as in ``external_torques``."""
        if isinstance(contact, Contact):  # a planar arm's contact, on the URDF planar_urdf writes
            contact = FrameContact(f"link{contact.link}", (contact.distance, 0.0, 0.0))
        pin, model, data = self._pin, self.model, self.workspace.data
        contact_id = _frame_id(model, contact.frame)
        pin.computeJointJacobians(model, data, self._configuration(q))
        pin.updateFramePlacement(model, data, contact_id)
        offset = data.oMf[contact_id].rotation @ np.asarray(contact.point, dtype=float)
        jacobian = pin.getFrameJacobian(model, data, contact_id, pin.LOCAL_WORLD_ALIGNED).copy()
        jacobian[:3] -= _skew(offset) @ jacobian[3:]  # the point's velocity, not the origin's
        wrench = np.zeros(6)
        wrench[self._wrench_rows] = f_ext
        return jacobian.T @ wrench

    def joint_segments(self, q: np.ndarray) -> list:
        """Per arm joint: (its link's frame name, the joint's origin, the next joint's origin
        (the end effector's after the last), the link frame's rotation and origin), in base
        axes at q; the segments along which ``contacts`` places its points."""
        pin, model, data = self._pin, self.model, self.workspace.data
        pin.framesForwardKinematics(model, data, self._configuration(q))
        joints = [j for j in range(1, model.njoints) if model.joints[j].nq == 1]
        tip = data.oMf[self.end_effector].translation
        out = []
        for k, j in enumerate(joints):
            frame = next(f for f in model.frames
                         if f.parentJoint == j and f.type == pin.FrameType.BODY)
            placement = data.oMf[model.getFrameId(frame.name)]
            end = data.oMi[joints[k + 1]].translation if k + 1 < len(joints) else tip
            out.append((frame.name, data.oMi[j].translation.copy(), end.copy(),
                        placement.rotation.copy(), placement.translation.copy()))
        return out

    def contact_placement(self, q: np.ndarray, contact=None) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3)) in base axes of a contact point (None: the tip)."""
        if contact is None:
            frame_id, point = self.end_effector, np.zeros(3)
        else:
            if isinstance(contact, Contact):
                contact = FrameContact(f"link{contact.link}", (contact.distance, 0.0, 0.0))
            frame_id, point = _frame_id(self.model, contact.frame), np.asarray(contact.point)
        self._pin.framesForwardKinematics(self.model, self.workspace.data, self._configuration(q))
        placement = self.workspace.data.oMf[frame_id]
        return placement.translation + placement.rotation @ point, placement.rotation.copy()

    def base_wrench(self, q, dq, ddq, f_ext=None, contact=None) -> np.ndarray:
        """F_b of (5) for any motion (q, q', q''), shape (m,)."""
        _, dyn = self.terms(q, dq)
        tau_b = np.zeros(self.task_dim)
        if f_ext is not None:
            tau_b = self.external_torques(q, np.asarray(f_ext, dtype=float), contact)[0]
        return base_wrench_from_terms(dyn, np.asarray(ddq, dtype=float), tau_b)

    # -- inverse kinematics ----------------------------------------------------------------
    def inverse_kinematics(self, x: np.ndarray, q_guess: np.ndarray | None = None,
                           elbow: str = "up") -> np.ndarray:
        """q with f(q) = x: Newton steps, damped least squares near singularities, warm-started.

        Starts from ``q_guess``, else from the last solution moved by J^-1 (x - x_last) (only a
        warm start: the result is the root near it), else from q0. ``elbow`` is not used: the branch
        is the one q0 lies on.
        """
        del elbow
        if q_guess is not None:
            q = np.array(q_guess, dtype=float)
        elif self.workspace.solved is not None:  # predictor: the last solution moved by J^-1 dx
            last_q, last = self.workspace.solved
            q = last_q + small.solve(last.jacobian, x - last.x)
        else:
            q = self.q_ref.copy()
        for _ in range(IK_MAX_ITERATIONS):
            self.workspace.solved = None
            kin = self.kinematics(q)
            error = kin.x - x
            if self.task == "planar":  # phi is an angle: any turn of 2 pi reaches the target
                error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
            if abs(error).max() < IK_TOLERANCE:
                self.workspace.solved = (q.copy(), kin)
                return q
            jac = kin.jacobian
            try:
                step = small.solve(jac, error)
            except np.linalg.LinAlgError:
                step = None
            if step is None or abs(step).max() > IK_MAX_STEP:  # near a singularity: damp
                step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(self.task_dim), error)
            q = q - step
        raise inverse_kinematics_failure(x)


def inverse_kinematics_failure(x: np.ndarray) -> ConfigurationError:
    """The error of UrdfArm.inverse_kinematics (and its twin in fast/urdf.py) that found no
    root for x within IK_MAX_ITERATIONS Newton steps."""
    return ConfigurationError(
        f"inverse kinematics did not converge for x_d = {np.round(x, 6).tolist()} within "
        f"{IK_MAX_ITERATIONS} steps (out of reach, or through a singularity)")


def _inverse_left_jacobian_rate(r: np.ndarray, omega: np.ndarray, a: np.ndarray) -> np.ndarray:
    """(d/dt Jl^-1(r)) w for r' = Jl^-1(r) w = A w, w the angular velocity in base axes."""
    return np.array(inverse_left_jacobian_rate(r.tolist(), omega.tolist(), (a @ omega).tolist()))


def inverse_left_jacobian_rate(r: list, omega: list, dr: list) -> tuple:
    """(d/dt Jl^-1(r)) w as three floats, from r, w and r' = Jl^-1(r) w as lists of floats.

    Jl^-1(r) = I - [r]x / 2 + beta(t) [r]x^2, beta = 1/t^2 - (1 + cos t) / (2 t sin t), t = |r|,
    so A' w = -r' x w / 2 + beta' (r.r'/t) r x (r x w) + beta (r' x (r x w) + r x (r' x w)).
    In plain floats: this runs on every right-hand side.
    """
    rx, ry, rz = r
    wx, wy, wz = omega
    dx, dy, dz = dr
    theta = math.sqrt(rx * rx + ry * ry + rz * rz)
    if theta < 1e-4:  # series: beta = 1/12 + t^2/720, beta'/t = 1/360
        beta, slope = 1.0 / 12.0 + theta * theta / 720.0, 1.0 / 360.0
    else:
        sin, cos = math.sin(theta), math.cos(theta)
        den = 2.0 * theta * sin
        beta = 1.0 / (theta * theta) - (1.0 + cos) / den
        d_ratio = (-sin * den - (1.0 + cos) * (2.0 * sin + 2.0 * theta * cos)) / (den * den)
        slope = (-2.0 / theta**3 - d_ratio) / theta
    rate = slope * (rx * dx + ry * dy + rz * dz)  # beta' (r . r') / t
    # r x w, r x (r x w), r' x w, r' x (r x w), r x (r' x w)
    aw = (ry * wz - rz * wy, rz * wx - rx * wz, rx * wy - ry * wx)
    raw = (ry * aw[2] - rz * aw[1], rz * aw[0] - rx * aw[2], rx * aw[1] - ry * aw[0])
    dw = (dy * wz - dz * wy, dz * wx - dx * wz, dx * wy - dy * wx)
    daw = (dy * aw[2] - dz * aw[1], dz * aw[0] - dx * aw[2], dx * aw[1] - dy * aw[0])
    rdw = (ry * dw[2] - rz * dw[1], rz * dw[0] - rx * dw[2], rx * dw[1] - ry * dw[0])
    return (-0.5 * dw[0] + rate * raw[0] + beta * (daw[0] + rdw[0]),
            -0.5 * dw[1] + rate * raw[1] + beta * (daw[1] + rdw[1]),
            -0.5 * dw[2] + rate * raw[2] + beta * (daw[2] + rdw[2]))


def _frame_id(model, name: str) -> int:
    return frame_id(model, name)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@lru_cache(maxsize=16)
def urdf_text(path: str, mtime: float, urdf: str, xacro_args: tuple = ()) -> str | None:
    """The expanded URDF of a xacro file with ``xacro_args`` ((name, value), ...); None for
    a plain URDF (read from its file). ``mtime`` keys the cache."""
    del mtime
    return expand_xacro(Path(path), dict(xacro_args), urdf) if is_xacro(path) else None


@lru_cache(maxsize=16)
def _cached_model(path: str, mtime: float, urdf: str, locked: tuple, xacro_args: tuple = ()):
    """The free-flyer model of a URDF file with ``locked`` ((name, value), ...) joints fixed."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it

    text = urdf_text(path, mtime, urdf, xacro_args)
    if text is None:
        check_urdf_file(path, urdf)  # before Pinocchio: a kinematic loop would crash it
    else:
        check_urdf_text(text, f"case key 'robot.urdf' = '{urdf}'")
    xml, mimics, renamed = prepared_xml(Path(path), urdf, text)
    try:
        model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    except (ValueError, RuntimeError) as err:
        raise CaseError(f"case key 'robot.urdf' = '{urdf}': not a valid URDF ({err})") from None
    return reduced_model(model, resolved_locks(model, dict(locked), mimics, renamed))


def load_urdf_arm(urdf: str, base_link: str, end_effector: str, q0, gravity,
                  task: str = "spatial", sensor_frame: str | None = None,
                  payload: float = 0.0, mass_scale: float = 1.0,
                  locked_joints: dict | None = None,
                  xacro_args: dict | None = None, payload_com=(0.0, 0.0, 0.0),
                  com=None) -> UrdfArm:
    """Build the model; CaseError for a missing file, unknown frames or too few joints.

    ``urdf`` is a path or a ``package://`` URI (models/urdf_source.py) of a URDF or a xacro
    file (expanded with ``xacro_args``, models/xacro_source.py); ``locked_joints``
    {name: value} are fixed (the reduced model). ``payload`` [kg] adds a point mass at the
    end-effector frame's origin (``payload_com`` [m] off it, in that frame's axes) and
    ``mass_scale`` scales every body's mass and inertia; ``com`` [m] moves each moving
    joint's body's centre of mass by (x, y, z) in the joint's frame (a plant that differs
    from the controller's model).
    """
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it


    path = resolve_uri(urdf)
    if not path.is_file():
        raise CaseError(f"case key 'robot.urdf' = '{urdf}': no such file")
    locked = tuple(sorted((locked_joints or {}).items()))
    arguments = tuple(sorted((xacro_args or {}).items()))
    key = (str(path.resolve()), path.stat().st_mtime, urdf)
    model = pin.Model(_cached_model(*key, locked, arguments))
    arm = arm_from_model(model, urdf, base_link, end_effector, q0, gravity, task, sensor_frame,
                         payload, mass_scale, payload_com, com)

    mass = arm.dynamics(arm.q_ref, np.zeros(arm.n_joints)).mass
    check_mass_matrix(mass, f"case key 'robot.urdf' = '{urdf}'",
                      lambda: massless_links(str(path), urdf_text(*key, arguments)))
    return arm


def planar_arm_from_xml(xml: str, q0, gravity: float) -> UrdfArm:
    """A planar URDF text (models/planar_urdf.py) as a planar-task UrdfArm, gravity along -y."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it

    model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    return arm_from_model(model, "planar arm", "base_link", "tip", q0, (0.0, -gravity, 0.0),
                          "planar", None, 0.0, 1.0)


def arm_from_model(model, urdf: str, base_link: str, end_effector: str, q0, gravity,
                   task: str, sensor_frame: str | None, payload: float,
                   mass_scale: float, payload_com=(0.0, 0.0, 0.0), com=None) -> UrdfArm:
    """Check frames and joint count of a free-flyer Pinocchio model, then wrap it; a
    ``payload`` [kg] point mass sits ``payload_com`` [m] off the end-effector frame's origin,
    in that frame's axes; ``com`` moves each moving joint's body's centre of mass (one
    (x, y, z) per joint, in its frame)."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it


    names = [f.name for f in model.frames]
    for key, name in (("base_link", base_link), ("end_effector", end_effector),
                      ("sensor_frame", sensor_frame or base_link)):
        if not model.existFrame(name):
            listed = ", ".join(n for n in names if n not in ("universe", "root_joint"))
            raise CaseError(f"case key 'robot.{key}' = '{name}': no such link or frame in "
                            f"the URDF (frames: {listed})")
    base = model.frames[frame_id(model, base_link)]
    sensor = model.frames[frame_id(model, sensor_frame or base_link)]
    for key, frame in (("base_link", base), ("sensor_frame", sensor)):
        if frame.parentJoint != 1:
            raise CaseError(f"case key 'robot.{key}' = '{frame.name}': not rigidly attached to "
                            "the URDF's root link, so it cannot carry the base sensor")
    if model.nq != model.nv + 1:
        raise CaseError(f"case key 'robot.urdf' = '{urdf}': multi-DOF joints (planar, "
                        "floating) are not supported; use revolute, continuous or prismatic "
                        "joints, or lock them with robot.locked_joints")
    joints = model.nv - 6
    task_dim = len(TASK_ROWS[task])
    found = ", ".join(model.names[2:])
    if joints < task_dim:
        raise CaseError(f"case key 'robot.urdf' = '{urdf}': the chain has {joints} joints "
                        f"({found}); the {task} task needs at least {task_dim} (choose another "
                        "end effector, or task = \"planar\" for a planar arm)")
    q0 = np.asarray(q0, dtype=float)
    if q0.size != joints:
        raise CaseError(f"case key 'robot.q0' has {q0.size} entries; expected {joints}, one per "
                        f"joint ({found}); or lock joints with robot.locked_joints = "
                        "{ name = value, ... }")
    model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    if mass_scale != 1.0:
        for i in range(1, model.njoints):
            body = model.inertias[i]
            model.inertias[i] = pin.Inertia(body.mass * mass_scale, body.lever,
                                            body.inertia * mass_scale)
    for i, offset in enumerate(com if com is not None else ()):
        body = model.inertias[2 + i]  # joint 1 is the root's free flyer
        model.inertias[2 + i] = pin.Inertia(body.mass, body.lever + np.asarray(offset, float),
                                            body.inertia)
    if payload > 0.0:
        tip = model.frames[frame_id(model, end_effector)]
        lever = tip.placement.act(np.asarray(payload_com, dtype=float))  # in the joint's frame
        model.appendBodyToJoint(tip.parentJoint, pin.Inertia(payload, lever, np.zeros((3, 3))),
                                pin.SE3.Identity())
    root = base.placement.inverse()  # the root's placement that puts base_link at the origin
    root_placement = pin.SE3ToXYZQUAT(root)
    sensor_in_root = sensor.placement
    arm = UrdfArm(model, frame_id(model, end_effector), sensor_in_root.toActionMatrix(),
                  np.asarray(root_placement, dtype=float), task, q0)
    _require_moving_joints(arm, end_effector)
    return arm


def _require_moving_joints(arm: UrdfArm, end_effector: str) -> None:
    """CaseError naming the joints that do not move the end effector (fingers, grippers). A
    position task leaves the tip's orientation free, so a wrist joint that only turns the tip
    moves it too (its posture is the null-space task's): there the whole frame Jacobian counts."""
    jac = arm.kinematics(arm.q_ref).jacobian
    if arm.task == "position":
        jac = arm.frame_jacobian(arm.q_ref)
    idle = [arm.model.names[2 + i] for i in range(arm.n_joints)
            if np.abs(jac[:, i]).max() < 1e-12]
    if idle:
        locks = ", ".join(f"{name} = 0.0" for name in idle)
        raise CaseError(f"case key 'robot.end_effector' = '{end_effector}': joint(s) "
                        f"{', '.join(idle)} do not move it; lock them with "
                        f"robot.locked_joints = {{ {locks} }}, or choose an end effector "
                        "beyond them")
