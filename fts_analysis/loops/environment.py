"""The environment: a fourth part of the loop, acting at the load's point.

``[environment]`` is a spring-damper, with an optional mass rigidly attached at the point, or
(``kind = "wall"``) a unilateral plane. Stiffness K_e and damping D_e act on the point's
displacement and twist in base axes (planar (p_x, p_y, angle); spatial (p, rotation vector)),
so the wrench on the robot is F = -K_e (p - p_0) - D_e p' - M_e p'' (M_e on the translations).
A wall with normal n (pointing from the wall to the robot) and a point w on it pushes only when
penetrated: depth d = n^T (w - p) > 0, force n max(0, k d - c n^T p').

Linearized at rest, the environment is a state feedback F = -E z on the loop's state, with
E = (I + M_e J_c B_a)^-1 (K_e C_p + D_e C_v + M_e J_c A_a) (A_a, B_a: the joint accelerations'
rows); ``couple_blocks`` folds it into the rigid loop's RestBlocks, so the continuous
linearization and the exact sampled discretization both see it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from fts_analysis.case.sections import (
    ONE_DOF_TASK,
    PLANAR_TASK,
    POSITION_TASK,
    SPATIAL_TASK,
    translation_rows,
)
from fts_analysis.errors import CaseError

USUAL_AXES = {1: ONE_DOF_TASK, 3: PLANAR_TASK, 6: SPATIAL_TASK}  # of an m-wrench, by default


@dataclass(frozen=True)
class Environment:
    """stiffness, damping (m, m) in base axes at the point; mass [kg] on the translations.

    kind "spring" (bilateral) or "wall" (normal (t,), unit; position (t,) a point on the
    plane, None: the point's rest position, touching at rest). ``axes``: the task axes of the
    wrench (None: the usual ones of an m-wrench, USUAL_AXES; a position task gives its own).
    """

    stiffness: np.ndarray
    damping: np.ndarray
    mass: float = 0.0
    kind: str = "spring"
    normal: np.ndarray | None = None
    position: np.ndarray | None = None
    axes: tuple | None = None

    @property
    def m(self) -> int:
        return self.stiffness.shape[0]

    @property
    def translations(self) -> list[int]:
        """The translational rows of the wrench."""
        return translation_rows(self.axes or USUAL_AXES[self.m])

    def mass_matrix(self) -> np.ndarray:
        rows = self.translations
        out = np.zeros((self.m, self.m))
        out[rows, rows] = self.mass
        return out


def spring_along(direction: np.ndarray, k: float, axes: tuple) -> np.ndarray:
    """k n n^T on the translational rows of a wrench on the task ``axes``, shape (m, m)."""
    rows, m = translation_rows(axes), len(axes)
    n = np.asarray(direction, dtype=float)
    out = np.zeros((m, m))
    out[np.ix_(rows, rows)] = k * np.outer(n, n)
    return out


def _matrix(section: dict, key: str, axes: tuple, kind: str) -> np.ndarray:
    value, m = section.get(key, 0.0), len(axes)
    if kind == "wall":
        if isinstance(value, list):
            raise CaseError(f"case key 'environment.{key}' = {value!r}: a wall takes one number "
                            "[N/m or N s/m] along its normal")
        return np.asarray(value, dtype=float)
    value = np.asarray(value, dtype=float)
    if value.ndim == 0:  # a point spring: the same on every translation, none on rotations
        value = np.diag([float(value) if i in translation_rows(axes) else 0.0 for i in range(m)])
    if value.ndim == 1:
        if value.size != m:
            raise CaseError(f"case key 'environment.{key}' has {value.size} entries; expected "
                            f"{m}, one per wrench axis at the point, or an {m}x{m} matrix")
        value = np.diag(value)
    if value.shape != (m, m):
        raise CaseError(f"case key 'environment.{key}': expected an {m}x{m} matrix")
    return value


def environment_of(case) -> Environment | None:
    """The case's [environment] on its task axes (None without one)."""
    section = case.document.get("environment")
    if not section:
        return None
    kind = section.get("kind", "spring")
    if "stiffness" not in section:
        raise CaseError("case key 'environment.stiffness' is missing; it is required in "
                        "[environment] (N/m: a number, one per wrench axis, or a matrix)")
    axes = case.axes
    stiffness = _matrix(section, "stiffness", axes, kind)
    damping = _matrix(section, "damping", axes, kind)
    mass = float(section.get("mass", 0.0))
    if kind == "spring":
        return Environment(stiffness, damping, mass, axes=axes)
    t = len(translation_rows(axes))
    push = np.atleast_1d(np.asarray(case.load.force, dtype=float))[translation_rows(axes)]
    default = -push if np.any(push) else [1.0] + [0.0] * (t - 1)  # facing the load's push
    normal = np.asarray(section.get("normal", default), dtype=float)
    largest = np.abs(normal).max() if normal.size else 0.0
    if normal.size != t or not (np.isfinite(largest) and largest > 0):
        raise CaseError(f"case key 'environment.normal' = {normal.tolist()}: expected a nonzero "
                        f"vector of {t} finite entries (the wall's normal in base axes)")
    normal = normal / largest  # first: the norm of [1e-200, 0] underflows to 0
    normal = normal / np.linalg.norm(normal)
    position = section.get("position")
    if position is not None and len(position) != t:
        raise CaseError(f"case key 'environment.position' has {len(position)} entries; "
                        f"expected {t} (a point on the wall [m], base axes)")
    return Environment(spring_along(normal, float(stiffness), axes),
                       spring_along(normal, float(damping), axes), mass, "wall", normal,
                       None if position is None else np.asarray(position, dtype=float), axes)


def feedback_rows(environment: Environment, blocks, c_p: np.ndarray, c_v: np.ndarray,
                  jc: np.ndarray) -> np.ndarray:
    """E (m, N): the linearized environment wrench is F = -E z (see the module docstring)."""
    e = environment.stiffness @ c_p + environment.damping @ c_v
    if environment.mass == 0.0:
        return e
    mass = environment.mass_matrix()
    lhs = np.eye(environment.m) + mass @ jc @ blocks.ddq_f
    return np.linalg.solve(lhs, e + mass @ jc @ blocks.ddq)


def couple_blocks(blocks, rows: np.ndarray):
    """The rigid loop's RestBlocks with F = -E z folded into the plant and the sensor."""
    return replace(blocks, ddq=blocks.ddq - blocks.ddq_f @ rows,
                   base_wrench=blocks.base_wrench - blocks.base_wrench_f @ rows)


class PointMotion:
    """The load point's displacement from rest and twist, for the nonlinear loop.

    Planar models: (p_x, p_y, angle) from ``contact_pose``; URDF models: (p, log(R R_0^T)), a
    position task p alone;
    the 1-DOF model: x. The twist is J_c(q) q' with J_c = (d tau_ext,m / dF)^T.
    """

    def __init__(self, model, contact, q0: np.ndarray) -> None:
        self.model, self.contact, self.m = model, contact, model.task_dim
        self.rest = np.zeros(self.m)
        self._rotation0 = None
        if hasattr(model, "contact_placement") and model.axes == SPATIAL_TASK:
            self._rotation0 = model.contact_placement(q0, contact)[1]
        self.rest = self.pose(q0)

    def pose(self, q: np.ndarray) -> np.ndarray:
        model = self.model
        if hasattr(model, "contact_pose"):
            return model.contact_pose(q, self.contact)
        if not hasattr(model, "contact_placement"):
            return model.kinematics(q).x  # the 1-DOF mass
        position, rotation = model.contact_placement(q, self.contact)
        if model.axes == POSITION_TASK:
            return position
        if model.axes == PLANAR_TASK:
            return np.array([position[0], position[1], np.arctan2(rotation[1, 0],
                                                                  rotation[0, 0])])
        import pinocchio  # Pinocchio (about 0.2 s): only URDF cases load it

        return np.concatenate([position, pinocchio.log3(rotation @ self._rotation0.T)])

    def displacement(self, q: np.ndarray) -> np.ndarray:
        return self.pose(q) - self.rest

    def twist(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        columns = [self.model.external_torques(q, e, self.contact)[1] for e in np.eye(self.m)]
        return np.column_stack(columns).T @ dq


def wall_depth(environment: Environment, motion: PointMotion, q, extra_p=0.0) -> float:
    """How far the point is inside the wall [m] (<= 0: apart); 0 for a spring."""
    if environment.kind != "wall":
        return 0.0
    return _depth(environment, motion, motion.displacement(q) + extra_p)


def _depth(environment: Environment, motion: PointMotion, p: np.ndarray) -> float:
    """wall_depth of the point displaced by ``p`` (m,) from its rest."""
    rows = environment.translations
    wall = np.zeros(len(rows)) if environment.position is None else (
        environment.position - motion.rest[rows])
    return float(environment.normal @ (wall - p[rows]))


def environment_wrench(environment: Environment, motion: PointMotion, q, dq, extra_p=0.0,
                       extra_v=0.0) -> np.ndarray:
    """The wrench (m,) the environment exerts at the point (no mass term); ``extra_p``,
    ``extra_v``: the point's motion with a compliant base's plate."""
    p, v = motion.displacement(q) + extra_p, motion.twist(q, dq) + extra_v
    if environment.kind == "spring":
        return -environment.stiffness @ p - environment.damping @ v
    rows = environment.translations
    n = environment.normal
    depth = _depth(environment, motion, p)  # p as wall_depth computes it, once
    out = np.zeros(environment.m)
    if depth <= 0.0:
        return out
    k, c = environment.stiffness[np.ix_(rows, rows)], environment.damping[np.ix_(rows, rows)]
    push = max(0.0, n @ k @ n * depth - (n @ c @ n) * (n @ v[rows]))
    out[rows] = push * n
    return out


def with_environment(environment: Environment, stiffness: np.ndarray) -> Environment:
    """The same environment with another stiffness matrix (margin scans)."""
    return replace(environment, stiffness=stiffness)


def contact_jacobian(loop) -> np.ndarray:
    """J_c (m, n) at q0: the contact point's twist per joint rate (J at the tip)."""
    return loop.wrench_maps(loop.q0)[1].T


def port_rows(loop) -> tuple[np.ndarray, np.ndarray]:
    """(C_p, C_v), each (m, N) on the rigid loop's state (q, q', x_d, x_d'): the contact
    point's displacement J_c dq and twist J_c dq'."""
    n, m = loop.n, loop.m
    jc = contact_jacobian(loop)
    c_p, c_v = np.zeros((m, 2 * n + 2 * m)), np.zeros((m, 2 * n + 2 * m))
    c_p[:, :n] = jc
    c_v[:, n:2 * n] = jc
    return c_p, c_v


def rigid_coupling_matrix(loop, environment: Environment) -> np.ndarray:
    """A of the rigid continuous loop coupled to ``environment`` at rest (closed form)."""
    blocks = loop.rest_blocks()
    c_p, c_v = port_rows(loop)
    rows = feedback_rows(environment, blocks, c_p, c_v, contact_jacobian(loop))
    return loop.state_matrices(couple_blocks(blocks, rows))[0]
