"""A planar n-link arm on a 3-axis base sensor (the paper's Fig. 5 for n = 3).

Conventions:
- joints rotate about z; angles are relative, counter-clockwise positive; link k's absolute
  angle is theta_k = q_1 + ... + q_k; base, first joint and sensor origin coincide;
- each link's mass is a point mass at its centre, with an optional inertia about that centre;
- gravity acts along -y with magnitude ``gravity``;
- task coordinates x = (x, y, phi): tip position and absolute orientation phi = theta_n;
- wrenches are (f_x, f_y, m_z), moments about the sensor origin;
- F_b is the wrench the arm exerts on the sensor, as in (1) where it enters as -F_b: at rest
  and without external force F_b = -g_b(q) = (0, -sum m_i g, -sum m_i g x_i).

Every term comes from the point-mass Jacobians: M = sum m_k J_k^T J_k + I_k j_k^T j_k, and the
bias of (1) with the base at rest is sum_k Jbar_k^T m_k a_k, a_k = J_k' q' the centripetal
acceleration of centre k (d'Alembert's principle; planar links have no gyroscopic term).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fts_analysis.case.sections import PLANAR_TASK, Contact
from fts_analysis.errors import ConfigurationError
from fts_analysis.generated.planar3_terms import planar3_kinematics, planar3_terms
from fts_analysis.models.base import (
    Dynamics,
    Kinematics,
    base_wrench_from_terms,
    forward_dynamics_from_terms,
    tip_torques,
)

SINGULAR_SINE = 1e-6  # |sin q_2| below this: the 3-link Jacobian is treated as singular


def _perp(v: np.ndarray) -> np.ndarray:
    """z x v for planar vectors along the last axis: (x, y) -> (-y, x)."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z-component of a x b along the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True)
class _Geometry:
    """Positions of a configuration: joint origins (n+1, 2) with the tip last, unit vectors
    (n, 2)."""

    theta: np.ndarray
    unit: np.ndarray
    joints: np.ndarray
    centres: np.ndarray


@dataclass(frozen=True)
class PlanarArm:
    """Planar serial arm with point masses at the link centres, on a base force sensor.

    Parameters
    ----------
    link_lengths : sequence of float, shape (n,)
        [m], > 0.
    link_masses : sequence of float, shape (n,)
        [kg], > 0.
    gravity : float
        [m/s^2] along -y.
    link_inertias : sequence of float, shape (n,), optional
        [kg m^2] about each link centre; zero by default (the paper's point masses).
    """

    link_lengths: tuple
    link_masses: tuple
    gravity: float = 9.81
    link_inertias: tuple | None = None
    _lengths: np.ndarray = field(init=False, repr=False, compare=False)
    _masses: np.ndarray = field(init=False, repr=False, compare=False)
    _inertias: np.ndarray = field(init=False, repr=False, compare=False)
    _lower: np.ndarray = field(init=False, repr=False, compare=False)
    parameters: tuple = field(init=False, repr=False, compare=False)  # l (n), m (n), I (n), g

    kind = "planar"

    def __post_init__(self) -> None:
        lengths = np.asarray(self.link_lengths, dtype=float)
        masses = np.asarray(self.link_masses, dtype=float)
        inertias = np.zeros_like(lengths) if self.link_inertias is None else np.asarray(
            self.link_inertias, dtype=float)
        if lengths.ndim != 1 or lengths.size == 0 or masses.shape != lengths.shape:
            raise ConfigurationError(
                f"link_masses has {masses.size} entries; expected {lengths.size}, one per link")
        if inertias.shape != lengths.shape:
            raise ConfigurationError(
                f"link_inertias has {inertias.size} entries; expected {lengths.size}")
        for name, values in (("link_lengths", lengths), ("link_masses", masses)):
            if not np.all(np.isfinite(values)) or np.any(values <= 0):
                raise ConfigurationError(f"{name} = {values.tolist()}: every entry must be > 0")
        if not np.all(np.isfinite(inertias)) or np.any(inertias < 0):
            raise ConfigurationError(f"link_inertias = {inertias.tolist()}: entries must be >= 0")
        object.__setattr__(self, "_lengths", lengths)
        object.__setattr__(self, "_masses", masses)
        object.__setattr__(self, "_inertias", inertias)
        # _lower[k, i] = 1 where joint i moves link k (i <= k)
        object.__setattr__(self, "_lower", np.tril(np.ones((lengths.size, lengths.size))))
        object.__setattr__(self, "parameters", (*lengths.tolist(), *masses.tolist(),
                                                 *inertias.tolist(), float(self.gravity)))

    @property
    def n_joints(self) -> int:
        return self._lengths.size

    task_dim = 3
    axes = PLANAR_TASK

    def _geometry(self, q: np.ndarray) -> _Geometry:
        theta = np.cumsum(q)
        unit = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        segments = self._lengths[:, None] * unit
        joints = np.vstack([np.zeros(2), np.cumsum(segments, axis=0)])
        return _Geometry(theta, unit, joints, joints[:-1] + 0.5 * segments)

    def _point_jacobians(self, points: np.ndarray, geo: _Geometry) -> np.ndarray:
        """Jacobians (k, 2, n) of points (k, 2), point k on link k: column i = z x (p_k - o_i)."""
        lever = points[:, None, :] - geo.joints[None, :-1, :]
        return np.swapaxes(_perp(lever) * self._lower[:, :, None], 1, 2)

    def _centripetal(self, geo: _Geometry, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """J' q' of the link centres (n, 2) and of the tip (2,)."""
        w2 = np.cumsum(dq) ** 2
        ends = self._lengths[:, None] * w2[:, None] * geo.unit
        before = np.vstack([np.zeros(2), np.cumsum(ends, axis=0)])
        return -(before[:-1] + 0.5 * ends), -before[-1]

    def terms(self, q: np.ndarray, dq: np.ndarray) -> tuple[Kinematics, Dynamics]:
        """Kinematics and dynamics at (q, q') in one evaluation (the simulation's hot path).

        The 3-link arm uses closed-form code generated with sympy; other arms the NumPy route.
        """
        if self.n_joints != 3:
            return self._kinematics_numpy(q, dq), self._dynamics_numpy(q, dq)
        v = np.array(planar3_terms(*np.asarray(q, float).tolist(),
                                   *np.asarray(dq, float).tolist(), *self.parameters))
        x, jac, jdq, mass, coupling = v[0:3], v[3:12], v[12:15], v[15:24], v[24:33]
        return (Kinematics(x, jac.reshape(3, 3), _base_jacobian(v[0], v[1]), jdq),
                Dynamics(mass.reshape(3, 3), coupling.reshape(3, 3), v[33:36], v[36:39],
                         v[39:42], v[42:45]))

    def kinematics(self, q: np.ndarray, dq: np.ndarray | None = None) -> Kinematics:
        """Tip pose x = (x, y, phi), J (3, n), J_b (3, 3) and J' q' (3,) (zero without q')."""
        if self.n_joints != 3:
            return self._kinematics_numpy(q, dq)
        if dq is not None:
            return self.terms(q, dq)[0]
        v = planar3_kinematics(*np.asarray(q, float).tolist(), *self.parameters[:3])
        return Kinematics(np.array(v[:3]), np.array(v[3:]).reshape(3, 3),
                          _base_jacobian(v[0], v[1]), np.zeros(3))

    def dynamics(self, q: np.ndarray, dq: np.ndarray) -> Dynamics:
        """M, M_c, C q', C_1 q', g, g_b at (q, q'); base rows are (f_x, f_y, m_z)."""
        if self.n_joints == 3:
            return self.terms(q, dq)[1]
        return self._dynamics_numpy(q, dq)

    def _kinematics_numpy(self, q: np.ndarray, dq: np.ndarray | None = None) -> Kinematics:
        q = np.asarray(q, dtype=float)
        geo = self._geometry(q)
        tip = geo.joints[-1]
        jac = np.empty((3, self.n_joints))
        jac[:2] = _perp(tip[None, :] - geo.joints[:-1]).T
        jac[2] = 1.0
        base_jac = _base_jacobian(tip[0], tip[1])
        jdq = np.zeros(3)
        if dq is not None:
            jdq[:2] = self._centripetal(geo, np.asarray(dq, dtype=float))[1]
        return Kinematics(np.array([tip[0], tip[1], geo.theta[-1]]), jac, base_jac, jdq)

    def _dynamics_numpy(self, q: np.ndarray, dq: np.ndarray) -> Dynamics:
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        geo = self._geometry(q)
        jac = self._point_jacobians(geo.centres, geo)  # (n, 2, n)
        acc, _ = self._centripetal(geo, dq)
        m, inertia, lower = self._masses, self._inertias, self._lower
        weighted = m[:, None, None] * jac
        mass = np.einsum("kai,kaj->ij", weighted, jac) + (lower.T * inertia) @ lower
        coupling = np.empty((3, self.n_joints))
        coupling[:2] = weighted.sum(axis=0)
        coupling[2] = np.einsum("ka,kai->i", _perp(geo.centres), weighted)  # c_k x (J_k col)
        coupling[2] += inertia @ lower
        momentum_rate = m[:, None] * acc  # m_k a_k, (n, 2)
        bias = np.einsum("kai,ka->i", jac, momentum_rate)
        base_bias = np.array([*momentum_rate.sum(axis=0),
                              _cross(geo.centres, momentum_rate).sum()])
        gravity = self.gravity * np.einsum("k,ki->i", m, jac[:, 1, :])
        total = m.sum()
        base_gravity = np.array([0.0, self.gravity * total,
                                 self.gravity * m @ geo.centres[:, 0]])
        return Dynamics(mass, coupling, bias, base_bias, gravity, base_gravity)

    def base_gravity_jacobian(self, q: np.ndarray) -> np.ndarray:
        """d g_b / dq, shape (3, n): only m_z = g sum m_k x_k varies, by g times M_c's x row."""
        rows = np.zeros((3, self.n_joints))
        rows[2] = self.gravity * self.dynamics(q, np.zeros(self.n_joints)).coupling[0]
        return rows

    def external_torques(self, q: np.ndarray, f_ext: np.ndarray,
                         contact: Contact | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(tau_ext,b (3,), tau_ext,m (n,)) of (2) for f_ext = (f_x, f_y, m_z) at a point.

        The point is the tip unless ``contact`` names a link and a distance from its joint.
        """
        q, f_ext = np.asarray(q, dtype=float), np.asarray(f_ext, dtype=float)
        if contact is None:
            return tip_torques(self.kinematics(q), f_ext)
        geo = self._geometry(q)
        link, distance = self.contact_point(contact)
        point = geo.joints[link] + distance * geo.unit[link]
        lever = _perp(point[None, :] - geo.joints[: link + 1])  # (link+1, 2)
        tau_m = np.zeros(self.n_joints)
        tau_m[: link + 1] = lever @ f_ext[:2] + f_ext[2]
        tau_b = np.array([f_ext[0], f_ext[1], _cross(point, f_ext[:2]) + f_ext[2]])
        return tau_b, tau_m

    def contact_pose(self, q: np.ndarray, contact: Contact | None = None) -> np.ndarray:
        """(p_x, p_y, the link's angle) of the contact point (the tip when None), shape (3,)."""
        geo = self._geometry(np.asarray(q, dtype=float))
        link, distance = self.contact_point(contact)
        point = geo.joints[link] + distance * geo.unit[link]
        return np.array([point[0], point[1], geo.theta[link]])

    def contact_point(self, contact: Contact | None) -> tuple[int, float]:
        """0-based link index and distance of a contact; the tip when ``contact`` is None."""
        if contact is None:
            return self.n_joints - 1, float(self._lengths[-1])
        if not 1 <= contact.link <= self.n_joints:
            raise ConfigurationError(
                f"contact link = {contact.link}: expected a link from 1 to {self.n_joints}")
        length = float(self._lengths[contact.link - 1])
        if not 0.0 <= contact.distance <= length:
            raise ConfigurationError(
                f"contact distance = {contact.distance:g} m: expected 0 to {length:g} m "
                f"(the length of link {contact.link})")
        return contact.link - 1, float(contact.distance)

    def base_wrench(self, q, dq, ddq, f_ext=None, contact: Contact | None = None) -> np.ndarray:
        """F_b of (5) for the motion (q, q', q''), shape (3,); f_ext at the tip or ``contact``."""
        kin, dyn = self.terms(q, dq)
        tau_b = np.zeros(3)
        if f_ext is not None:
            f_ext = np.asarray(f_ext, dtype=float)
            tau_b = (tip_torques(kin, f_ext)[0] if contact is None
                     else self.external_torques(q, f_ext, contact)[0])
        return base_wrench_from_terms(dyn, np.asarray(ddq, float), tau_b)

    def forward_dynamics(self, q, dq, tau, f_ext=None, contact: Contact | None = None):
        """q'' of (4), shape (n,), under joint torques ``tau`` and f_ext at the tip or
        ``contact``."""
        tau_m = np.zeros(self.n_joints)
        if f_ext is not None:
            tau_m = self.external_torques(q, f_ext, contact)[1]
        return forward_dynamics_from_terms(self.dynamics(q, dq), np.asarray(tau, float), tau_m)

    def inverse_kinematics(self, x: np.ndarray, q_guess: np.ndarray | None = None,
                           elbow: str = "up") -> np.ndarray:
        """Joint angles q (3,) reaching the pose x = (x, y, phi) of a 3-link arm.

        ``elbow`` "up" takes q_2 <= 0 (the paper's pose), "down" q_2 >= 0. When ``q_guess`` is
        given, its sign of q_2 chooses the branch instead. Raises ConfigurationError when the
        wrist point is out of reach or the result is singular.
        """
        if self.n_joints != 3:
            raise ConfigurationError(
                f"inverse kinematics in (x, y, phi) needs 3 links; this arm has {self.n_joints}")
        if elbow not in ("up", "down"):
            raise ConfigurationError(f"elbow = {elbow!r}: expected \"up\" or \"down\"")
        l1, l2, l3 = self._lengths
        px, py, phi = x.tolist() if isinstance(x, np.ndarray) else (float(v) for v in x)
        wx, wy = px - l3 * math.cos(phi), py - l3 * math.sin(phi)
        cos_q2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        if abs(cos_q2) > 1.0:
            reach = math.hypot(wx, wy)
            raise ConfigurationError(
                f"pose x = ({px:.6g}, {py:.6g}, {phi:.6g}) is out of reach: the wrist is "
                f"{reach:.6g} m from the base, reachable {abs(l1 - l2):.6g} to {l1 + l2:.6g} m")
        negative = elbow == "up" if q_guess is None else q_guess[1] <= 0
        q2 = -math.acos(cos_q2) if negative else math.acos(cos_q2)
        q1 = math.atan2(wy, wx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
        if abs(math.sin(q2)) < SINGULAR_SINE:
            require_regular(self, np.array([q1, q2, phi - q1 - q2]))
        return np.array([q1, q2, phi - q1 - q2])


def _base_jacobian(tip_x: float, tip_y: float) -> np.ndarray:
    """J_b of a planar tip at (x, y): base translation moves it 1:1, base rotation by z x r."""
    return np.array([[1.0, 0.0, -tip_y], [0.0, 1.0, tip_x], [0.0, 0.0, 1.0]])


def require_regular(model: PlanarArm, q: np.ndarray, key: str | None = None) -> None:
    """Raise ConfigurationError where the 3-link Jacobian is singular (det J = l1 l2 sin q_2);
    ``key``: the case key the error names (robot.q0 at q0)."""
    if model.n_joints > 3:  # redundant: J (3, n) must have full rank
        sigma = np.linalg.svd(model.kinematics(np.asarray(q, dtype=float)).jacobian,
                              compute_uv=False)
        if sigma[-1] < SINGULAR_SINE * sigma[0]:
            raise ConfigurationError(f"q = {np.round(q, 6).tolist()}: the Jacobian J is "
                                     f"singular (singular values {np.round(sigma, 9).tolist()})",
                                     key=key)
        return
    if model.n_joints == 3 and abs(math.sin(q[1])) < SINGULAR_SINE:
        raise ConfigurationError(
            f"q = {np.round(q, 6).tolist()}: the Jacobian J is singular (sin q2 = "
            f"{math.sin(q[1]):.2g}; the arm is stretched or folded); move q0[1] (joint 2) "
            "away from 0 and pi, e.g. to -0.5 or 0.5 rad", key=key)
