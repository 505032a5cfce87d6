"""The loop on a compliant sensor: a spring-damper carries the base, so F_b is a spring force.

[sensor] stiffness K_s and damping D_s (diagonal, per task axis: 3 planar, 6 spatial) and the
moving plate's ``base_mass`` [kg] and ``base_inertia`` [kg m^2] (about each rotation axis). The base
is now free in the task's wrench directions; the plant is the arm with its base (Pinocchio, the
planar arm through its URDF), and

  [M_bb + m_s  M_c; M_c^T  M] [xi''; q''] + C v + g(xi, q) = [-(K_s xi + D_s xi') + tau_ext,b;
                                                              tau + tau_ext,m]
  F_b = K_s xi + D_s xi'   (what the sensor reads: the well-posed version of (5))

with xi the sensor plate's small twist displacement. The admittance and the PD are the rigid
loop's. At rest the spring carries the weight: xi_0 = -K_s^-1 g_b(q0).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fts_analysis.errors import CaseError
from fts_analysis.fast import sensor_twin_for
from fts_analysis.loops.cartesian import CartesianLoop, central_differences
from fts_analysis.loops.plant import planar_pinocchio_arm
from fts_analysis.loops.sensor import CALIBRATION_KEYS
from fts_analysis.numerics import small


@dataclass(frozen=True)
class CompliantLoop:
    """State (xi (k), q (n), xi' (k), q' (n), x_d (m), x_d' (m)); k = m task wrench axes."""

    loop: CartesianLoop
    arm: object  # UrdfArm of the plant, same kinematics as loop.model
    stiffness: np.ndarray
    damping: np.ndarray
    base_mass: float = 0.0
    base_inertia: float = 0.0
    fused_evaluation: bool = True  # False: always the code below (tests/fast/ compares)
    _plate: np.ndarray = field(init=False, repr=False, compare=False)
    _sag: np.ndarray = field(init=False, repr=False, compare=False)
    plant_twin: object = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        k = self.loop.m
        plate = np.zeros((k + self.loop.n, k + self.loop.n))
        translations, rotations = ([0, 1], [2]) if k == 3 else ([0, 1, 2], [3, 4, 5])
        plate[translations, translations] = self.base_mass
        plate[rotations, rotations] = self.base_inertia
        object.__setattr__(self, "_plate", plate)
        g_b = self.loop.model.dynamics(self.loop.q0, np.zeros(self.loop.n)).base_gravity
        object.__setattr__(self, "_sag", -np.linalg.solve(self.stiffness, g_b))  # xi_0
        mass, _, _ = self.arm.floating_terms(np.zeros(k), np.zeros(k), self.loop.q0,
                                             np.zeros(self.loop.n))
        if np.linalg.eigvalsh(mass + plate)[0] <= 1e-9 * np.abs(mass).max():
            raise CaseError("[sensor]: the base has no mass or no rotational inertia to move "
                            "with the sensor plate; set sensor.base_mass and "
                            "sensor.base_inertia > 0")
        # fast/'s tested twin of plant_response, or None; plant_response hands over to it
        object.__setattr__(self, "plant_twin",
                           sensor_twin_for(self) if self.fused_evaluation else None)

    @property
    def n(self) -> int:
        return self.loop.n

    @property
    def m(self) -> int:
        return self.loop.m

    @property
    def axes(self) -> tuple:
        return self.loop.axes

    @property
    def plate_inertia(self) -> np.ndarray:
        """The sensor plate's mass and inertia (k + n, k + n), on the base's rows only."""
        return self._plate

    @property
    def x0(self) -> np.ndarray:
        return self.loop.x0

    @property
    def impedance(self):
        return self.loop.impedance

    def split(self, z: np.ndarray):
        n, m = self.n, self.m
        return (z[:m], z[m:m + n], z[m + n:2 * m + n], z[2 * m + n:2 * m + 2 * n],
                z[2 * (m + n):2 * (m + n) + m], z[2 * (m + n) + m:])

    def rest_state(self) -> np.ndarray:
        loop = self.loop
        return np.concatenate([self._sag, loop.q0, np.zeros(self.m + self.n), loop.x0,
                               np.zeros(self.m)])

    def sensor_force(self, base, dbase) -> np.ndarray:
        return self.stiffness @ base + self.damping @ dbase

    def plant_response(self, base, q, dbase, dq, tau, f_ext):
        """(the plate's and the joints' accelerations (m + n,), F_b (m,)) under the joint
        torque ``tau`` and the wrench ``f_ext`` at the load's point."""
        if self.plant_twin is not None:  # fast/: the tested twin of the code below
            return self.plant_twin.plant_response(base, q, dbase, dq, tau, f_ext)
        mass, nle, _ = self.arm.floating_terms(base, dbase, q, dq)
        f_b = self.sensor_force(base, dbase)
        tau_b, tau_m = self.arm.external_torques(q, f_ext, self.loop.contact) if np.any(
            f_ext) else (np.zeros(self.m), np.zeros(self.n))
        generalized = np.concatenate([tau_b - f_b, tau + tau_m]) - nle
        return small.solve(mass + self._plate, generalized), f_b

    def rhs(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        loop = self.loop
        base, q, dbase, dq, x_d, dx_d = self.split(z)
        q_d, dq_d = loop.setpoints(x_d, dx_d)
        tau = loop.joint_torque(q, dq, q_d, dq_d)
        acceleration, f_b = self.plant_response(base, q, dbase, dq, tau, f_ext)
        ddx_d = loop.admittance(x_d, dx_d, q_d, dq_d, loop.sensor_reading(f_b))
        return np.concatenate([dbase, dq, acceleration, dx_d, ddx_d])

    def linearize(self, z: np.ndarray, f_ext: np.ndarray, step: float = 1e-7):
        """(A, B) by central differences of the right-hand side."""
        return central_differences(self.rhs, z, np.asarray(f_ext, dtype=float), step)

    def linearize_at_rest(self):
        return self.linearize(self.rest_state(), np.zeros(self.m))

    def pose(self, z: np.ndarray) -> np.ndarray:
        """x = f(q) + J_b (xi - xi_0): the end effector moves with the plate (first order in
        xi), measured from the plate's rest deflection under the robot's weight."""
        base, q = self.split(z)[:2]
        kin = self.loop.model.kinematics(q)
        return kin.x + kin.base_jacobian @ (base - self._sag)

    def setpoint(self, z: np.ndarray) -> np.ndarray:
        return self.split(z)[4]

    def measured_wrench(self, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        base, _, dbase = self.split(z)[:3]
        return self.loop.sensor_reading(self.sensor_force(base, dbase))


def with_stiffness(compliant: CompliantLoop, scale: float) -> CompliantLoop:
    """The same loop on a sensor ``scale`` times as stiff (damping kept)."""
    return CompliantLoop(compliant.loop, compliant.arm, compliant.stiffness * scale,
                         compliant.damping, compliant.base_mass, compliant.base_inertia,
                         compliant.fused_evaluation)


def compliant_loop(case, loop: CartesianLoop) -> CompliantLoop | None:
    """The loop of a case with a [sensor] section on its compliant sensor (None without one)."""
    section = case.document.get("sensor")
    if not section or set(section) <= set(CALIBRATION_KEYS):
        return None  # no [sensor], or its calibration alone: the base stays rigid
    m = loop.m
    if "stiffness" not in section:
        raise CaseError("case key 'sensor.stiffness' is missing; it is required in [sensor] "
                        "with damping, base_mass or base_inertia (a [sensor] with only gain, "
                        "misalignment and bias keeps the base rigid)", key="sensor.stiffness")
    stiffness = np.asarray(section["stiffness"], dtype=float)
    damping = np.asarray(section.get("damping", [0.0] * m), dtype=float)
    for key, value in (("stiffness", stiffness), ("damping", damping)):
        if value.size != m:
            raise CaseError(f"case key 'sensor.{key}' has {value.size} entries; expected {m}, "
                            "one per task wrench axis")
    return CompliantLoop(loop, plant_arm(case, loop), np.diag(stiffness), np.diag(damping),
                         section.get("base_mass", 0.0), section.get("base_inertia", 0.0))


def plant_arm(case, loop: CartesianLoop):
    """A Pinocchio model of the plant with its base: [plant]'s, or the controller's own."""
    if loop.plant_model is not None:
        return loop.plant_model
    if case.kind == "urdf":
        return loop.model

    return planar_pinocchio_arm(case.robot)
