"""The loop as a composition of its parts: robot (+ [plant]), base, controller, environment.

- base: ``RigidBase`` (F_b from (5)) or ``CompliantBase`` ([sensor]: the base on a
  spring-damper, F_b the spring force); each gives the physical state y, its rate under a
  joint torque and a wrench at the load's point, and the sensor's reading;
- controller: continuous (the admittance's (x_d, x_d') appended to y, ``ContinuousLoop``) or
  sampled ([implementation], sampled_simulation.py drives any base);
- environment: none, a spring-damper at the load's point or a wall (loops/environment.py):
  a wrench that depends on the point's motion, added to the load.

The rigid continuous loop without an environment is CartesianLoop itself (its closed-form
linearization is the integrator's Jacobian); every other combination is composed here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.errors import CaseError
from fts_analysis.loops.cartesian import central_differences
from fts_analysis.loops.compliant import compliant_loop
from fts_analysis.loops.environment import (
    Environment,
    PointMotion,
    environment_of,
    environment_wrench,
    rigid_coupling_matrix,
    wall_depth,
)


class RigidBase:
    """y = (q, q'); F_b from (5) on the plant."""

    def __init__(self, loop) -> None:
        self.loop, self.n = loop, loop.n

    def rest(self) -> np.ndarray:
        return np.concatenate([self.loop.q0, np.zeros(self.n)])

    def joints(self, y: np.ndarray):
        return y[:self.n], y[self.n:2 * self.n]

    def response(self, y, q_d, dq_d, f_ext):
        """(y', F_b) under the continuous PD (25) toward (q_d, q_d')."""
        q, dq = self.joints(y)
        ddq, f_b = self.loop.plant(q, dq, q_d, dq_d, f_ext)
        return np.concatenate([dq, ddq]), f_b

    def plant_at(self, y):
        """((q_d, q_d', f_ext) -> (q'' (n,), F_b (m,)) under the continuous PD at a fixed y,
        the pose there (m,)) (CartesianLoop.plant_at)."""
        return self.loop.plant_at(*self.joints(y))

    def held_accelerations(self, q_d, dq_d, f_ext):
        """q'' (n,) as a function of y under the continuous PD toward a held (q_d, q_d')
        and a held load (CartesianLoop.held_accelerations)."""
        return self.loop.held_accelerations(q_d, dq_d, f_ext)

    def response_under_torque(self, y, tau, f_ext):
        """(y', F_b) under a held joint torque (a sampled PD)."""
        q, dq = self.joints(y)
        ddq, f_b = self.loop.plant_under_torque(q, dq, tau, f_ext)
        return np.concatenate([dq, ddq]), f_b

    def reading(self, y, q_d, dq_d, f_ext) -> np.ndarray:
        """F_b (m,) the sensor reads under the continuous PD (25) toward (q_d, q_d')."""
        q, dq = self.joints(y)
        return self.loop.plant(q, dq, q_d, dq_d, f_ext)[1]

    def reading_under_torque(self, y, tau, f_ext) -> np.ndarray:
        """F_b (m,) the sensor reads under a held joint torque."""
        return self.response_under_torque(y, tau, f_ext)[1]

    def pose(self, y) -> np.ndarray:
        return self.loop.model.kinematics(self.joints(y)[0]).x

    def point_offset(self, y):
        """The load point's extra displacement and twist from the base's own motion: none."""
        return 0.0, 0.0


class CompliantBase:
    """y = (xi, q, xi', q') of the compliant sensor's plate and the joints (loops/compliant)."""

    def __init__(self, compliant) -> None:
        self.compliant, self.loop = compliant, compliant.loop
        self.n, self.m = compliant.n, compliant.m
        self._maps = None

    def rest(self) -> np.ndarray:
        return self.compliant.rest_state()[:2 * (self.m + self.n)]

    def joints(self, y: np.ndarray):
        m, n = self.m, self.n
        return y[m:m + n], y[2 * m + n:2 * m + 2 * n]

    def response_under_torque(self, y, tau, f_ext):
        m, n = self.m, self.n
        base, q, dbase, dq = y[:m], y[m:m + n], y[m + n:2 * m + n], y[2 * m + n:]
        acceleration, f_b = self.compliant.plant_response(base, q, dbase, dq, tau, f_ext)
        return np.concatenate([dbase, dq, acceleration]), self.loop.sensor_reading(f_b)

    def response(self, y, q_d, dq_d, f_ext):
        q, dq = self.joints(y)
        return self.response_under_torque(y, self.loop.joint_torque(q, dq, q_d, dq_d), f_ext)

    def reading(self, y, q_d=None, dq_d=None, f_ext=None) -> np.ndarray:
        """F_b = K_s xi + D_s xi' (m,): the spring's force, whatever the torque and the load."""
        m, n = self.m, self.n
        return self.loop.sensor_reading(self.compliant.sensor_force(y[:m], y[m + n:2 * m + n]))

    def reading_under_torque(self, y, tau=None, f_ext=None) -> np.ndarray:
        return self.reading(y)

    def pose(self, y) -> np.ndarray:
        z = np.concatenate([y, self.loop.x0, np.zeros(self.m)])
        return self.compliant.pose(z)

    def point_offset(self, y):
        """The plate's twist moves the point by T_b^T (xi - xi_0), first order in xi."""
        if self._maps is None:
            self._maps = self.loop.wrench_maps(self.loop.q0)[0].T
        m, n = self.m, self.n
        rest = self.compliant._sag  # xi_0, the first m entries of its rest state
        return self._maps @ (y[:m] - rest), self._maps @ y[m + n:2 * m + n]


@dataclass
class EnvironmentForce:
    """The environment's wrench at the load's point for a base state y."""

    environment: Environment
    motion: PointMotion
    base: object

    def __call__(self, y: np.ndarray) -> np.ndarray:
        q, dq = self.base.joints(y)
        extra_p, extra_v = self.base.point_offset(y)
        return environment_wrench(self.environment, self.motion, q, dq, extra_p, extra_v)

    def contact_state(self, y: np.ndarray) -> tuple[float, np.ndarray]:
        """(penetration depth of a wall [m] (<= 0: apart), the wrench)."""
        q, _ = self.base.joints(y)
        extra_p, _ = self.base.point_offset(y)
        return wall_depth(self.environment, self.motion, q, extra_p), self(y)


class ContinuousLoop:
    """A base with the continuous admittance and an environment: z = (y, x_d, x_d').

    The interface of CartesianLoop that simulation.py reads: rest_state, rhs,
    linearize_at_rest, pose, setpoint, measured_wrench, x0, impedance.
    """

    def __init__(self, loop, base, environment: Environment | None, jacobian=None) -> None:
        self.loop, self.base, self.m = loop, base, loop.m
        self.size = base.rest().size
        self.force = (None if environment is None else
                      EnvironmentForce(environment, PointMotion(loop.model, loop.contact,
                                                                loop.q0), base))
        self._jacobian = jacobian

    @property
    def x0(self):
        return self.loop.x0

    @property
    def impedance(self):
        return self.loop.impedance

    def rest_state(self) -> np.ndarray:
        return np.concatenate([self.base.rest(), self.loop.x0, np.zeros(self.m)])

    def _parts(self, z):
        return z[:self.size], z[self.size:self.size + self.m], z[self.size + self.m:]

    def total_force(self, z, f_ext) -> np.ndarray:
        y = z[:self.size]
        return f_ext if self.force is None else f_ext + self.force(y)

    def rhs(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        y, x_d, dx_d = self._parts(z)
        loop = self.loop
        q_d, dq_d = loop.setpoints(x_d, dx_d)
        rate, f_b = self.base.response(y, q_d, dq_d, self.total_force(z, f_ext))
        return np.concatenate([rate, dx_d, loop.admittance(x_d, dx_d, q_d, dq_d, f_b)])

    def linearize_at_rest(self):
        if self._jacobian is not None:
            return self._jacobian, None

        return central_differences(self.rhs, self.rest_state(), np.zeros(self.m), 1e-7)

    def pose(self, z) -> np.ndarray:
        return self.base.pose(z[:self.size])

    def setpoint(self, z) -> np.ndarray:
        return self._parts(z)[1]

    def measured_wrench(self, z, f_ext) -> np.ndarray:
        y, x_d, dx_d = self._parts(z)
        q_d, dq_d = self.loop.setpoints(x_d, dx_d)
        return self.base.response(y, q_d, dq_d, self.total_force(z, f_ext))[1]


@dataclass(frozen=True)
class Composition:
    """The parts of a case's loop: ``base`` (RigidBase | CompliantBase), ``force`` (the
    environment's wrench of y, or None) and ``continuous`` (what a continuous controller
    integrates: CartesianLoop, CompliantLoop or ContinuousLoop)."""

    loop: object
    base: object
    force: EnvironmentForce | None
    continuous: object


def compose(case, loop) -> Composition:
    """The composition of a case: robot (loop, with [plant]), base ([sensor]) and
    environment ([environment]); the controller part is chosen by [implementation]."""
    compliant = None
    if case.kind != "one-dof":
        compliant = compliant_loop(case, loop)
    base = RigidBase(loop) if compliant is None else CompliantBase(compliant)
    environment = environment_of(case)
    if environment is None:
        return Composition(loop, base, None, loop if compliant is None else compliant)
    if environment.mass:
        raise CaseError("case key 'environment.mass': the analysis couples the mass; the "
                        "simulation does not yet (set it to 0 to simulate)")
    jacobian = None
    if compliant is None:
        jacobian = rigid_coupling_matrix(loop, environment)
    continuous = ContinuousLoop(loop, base, environment, jacobian)
    return Composition(loop, base, continuous.force, continuous)


def contact_summary(composition: Composition, result, load_force) -> dict | None:
    """Impact and settling at the load's point: penetration, wrench, contact losses.

    ``settled``: over the last tenth of the run the point stays in contact and the wrench
    varies by at most 2% (a loop that chatters on a wall, or still pushes harder, has not).
    """
    force = composition.force
    if force is None or result.t.size == 0:
        return None
    size = composition.base.rest().size
    samples = [force.contact_state(z[:size]) for z in result.states]
    depth = np.array([s[0] for s in samples])
    wrench = np.array([s[1] for s in samples])
    magnitude = np.linalg.norm(wrench, axis=1)
    wall = force.environment.kind == "wall"
    touching = depth > 0 if wall else np.ones(depth.size, bool)
    first = int(np.argmax(touching)) if touching.any() else None
    losses = int(np.sum(touching[:-1] & ~touching[1:])) if first is not None else 0
    tail = slice(int(0.9 * magnitude.size), None)
    scale = max(np.abs(magnitude[tail]).mean(), 1e-9)
    settled = bool(result.success and magnitude.size > 10 and touching[tail].all()
                   and np.ptp(magnitude[tail]) <= 0.02 * scale)
    return {"kind": force.environment.kind,
            "impact_time": None if first is None else float(result.t[first]),
            "max_penetration": float(max(depth.max(), 0.0)),
            "max_force": float(magnitude.max()), "final_force": wrench[-1].tolist(),
            "contact_losses": losses, "settled": bool(settled)}
