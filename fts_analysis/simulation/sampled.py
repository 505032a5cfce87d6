"""The continuous plant with the discrete AdmittanceController: what runs on a robot.

Each period: F_b is measured on the plant with the set-point (or, with a sampled PD, the
torque) held so far, the controller steps once, and the plant is integrated over the period
with the new set-point held; a sampled PD recomputes its torque from the measured joints every
``pd_sample_time`` and holds it. Integration: classical Runge-Kutta in substeps of at most
0.2 / |lambda| for the plant's fastest rest eigenvalue (truncation below 1e-6 per step on that
strongly damped mode, far less on the slow ones). On a compliant sensor (continuous PD, no
environment) that mode is the sensor's and costs about 50 substeps per millisecond, so the
plant takes exponential steps instead (ExponentialSteps: the rest Jacobian exactly, the
remainder by ETDRK4) at 0.035 / |lambda| of the rigid arm's fastest mode: paper-L on a 1e7
N/m sensor, 0.5 s, in 5.4x fewer evaluations, within 3.5e-10 m of Runge-Kutta at a quarter
step where the shipped Runge-Kutta is within 6.7e-10 m. Samples are taken at the
controller's instants.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import expm

from fts_analysis.case.limits import MAX_SIMULATION_SECONDS
from fts_analysis.errors import FtsError, ResourceError
from fts_analysis.loops.cartesian import CartesianLoop, central_differences
from fts_analysis.loops.composed import RigidBase
from fts_analysis.loops.controller import AdmittanceController
from fts_analysis.simulation.continuous import (
    DIVERGENCE_NORM,
    MAX_RHS,
    LoadStep,
    SimulationResult,
    desired_response,
)

RK4_REACH = 0.2  # |lambda| h of the fastest plant mode per Runge-Kutta substep
# |lambda| h of the rigid arm's fastest mode per exponential step: paper-L on a 1e7 N/m sensor,
# 0.5 s, then lands below the Runge-Kutta error against Runge-Kutta at a quarter step
# (3.5e-10 against 6.7e-10 m; 0.05 gives 1.5e-9, 0.025 gives 1.2e-10)
EXPONENTIAL_REACH = 0.035


class SampledPlant:
    """A base part (loops/composed.py: rigid or compliant) between controller samples, with a
    continuous or a sampled PD, and the environment's wrench added to the load."""

    def __init__(self, loop: CartesianLoop, implementation, base=None, force=None) -> None:
        self.loop, self.n = loop, loop.n
        self.base = base or RigidBase(loop)
        self.force = force
        self.period, self.pd_steps = implementation.sample_time, implementation.pd_steps
        self.sampled_pd = implementation.pd_sample_time is not None
        fastest, jac = self._fastest_rate()
        self.substeps = max(1, int(np.ceil(fastest * self.period / self.pd_steps / RK4_REACH)))
        self.exponential = self._exponential_steps(jac)
        self.held = loop.joint_torque(loop.q0, np.zeros(loop.n), loop.q0, np.zeros(loop.n))
        self.count = 0

    def _fastest_rate(self) -> float:
        """|lambda| of the plant's fastest mode at rest, set-point held (environment on)."""
        n, loop = self.n, self.loop
        if isinstance(self.base, RigidBase) and self.force is None:
            jac = _rigid_jacobian(loop)
        else:
            rest = self.base.rest()
            jac = central_differences(
                lambda t, y, f: self.base.response(y, loop.q0, np.zeros(n), self._total(y, f))[0],
                rest, np.zeros(loop.m), 1e-7)[0]
        return float(np.abs(np.linalg.eigvals(jac)).max()), jac

    def _exponential_steps(self, jac: np.ndarray):
        """ExponentialSteps for a compliant base under the continuous PD with no environment
        (its stiff sensor modes set the Runge-Kutta substeps; the exponential steps take the
        rigid arm's count), else None."""
        if isinstance(self.base, RigidBase) or self.force is not None or self.sampled_pd:
            return None
        slow = float(np.abs(np.linalg.eigvals(_rigid_jacobian(self.loop))).max())
        substeps = max(1, int(np.ceil(slow * self.period / EXPONENTIAL_REACH)))
        if substeps >= self.substeps:
            return None
        return ExponentialSteps(jac, self.base.rest(), self.period / substeps, substeps)

    def _total(self, y, f):
        return f if self.force is None else f + self.force(y)

    def rest(self) -> np.ndarray:
        return self.base.rest()

    def measure(self, y: np.ndarray, q_d, dq_d, f) -> np.ndarray:
        """F_b now, with the set-point (or the torque) held so far."""
        if self.sampled_pd:
            return self.base.response_under_torque(y, self.held, self._total(y, f))[1]
        return self.base.response(y, q_d, dq_d, self._total(y, f))[1]

    def advance(self, t: float, y: np.ndarray, q_d, dq_d, f) -> np.ndarray:
        """The plant state one controller period later."""
        if self.exponential is not None:
            self.count += 4 * self.exponential.substeps
            return self.exponential.advance(lambda v: self._held_setpoint(t, v, q_d, dq_d, f), y)
        if not self.sampled_pd:
            return self._runge_kutta(self._held_setpoint, t, y, self.period, (q_d, dq_d, f))
        step = self.period / self.pd_steps
        for j in range(self.pd_steps):
            q, dq = self.base.joints(y)
            self.held = self.loop.joint_torque(q, dq, q_d, dq_d)
            y = self._runge_kutta(self._held_torque, t + j * step, y, step, (self.held, f))
        return y

    def _held_setpoint(self, t, y, q_d, dq_d, f):
        return self.base.response(y, q_d, dq_d, self._total(y, f))[0]

    def _held_torque(self, t, y, tau, f):
        return self.base.response_under_torque(y, tau, self._total(y, f))[0]

    def _runge_kutta(self, rhs, t: float, y: np.ndarray, span: float, args) -> np.ndarray:
        """``substeps`` classical RK4 steps over ``span``."""
        h = span / self.substeps
        for i in range(self.substeps):
            s = t + i * h
            k1 = rhs(s, y, *args)
            k2 = rhs(s + h / 2, y + h / 2 * k1, *args)
            k3 = rhs(s + h / 2, y + h / 2 * k2, *args)
            k4 = rhs(s + h, y + h * k3, *args)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.count += 4 * self.substeps
        return y


class ExponentialSteps:
    """Cox and Matthews' ETDRK4 for y' = f(y) split as J (y - y_r) + N(y), J the plant's
    Jacobian at rest: the stiff linear part (a compliant sensor's fast modes) is integrated
    exactly by e^{hJ} and the phi functions, the remainder N = f - J (y - y_r) to fourth
    order, so the step follows the arm's own rates instead of the sensor's."""

    def __init__(self, jac: np.ndarray, rest: np.ndarray, h: float, substeps: int) -> None:
        self.jac, self.rest, self.substeps = jac, rest, substeps
        phi, half = _phi_functions(h * jac, 3), _phi_functions(0.5 * h * jac, 1)
        self.e, self.e_half, self.q = phi[0], half[0], 0.5 * h * half[1]
        self.f1 = h * (phi[1] - 3.0 * phi[2] + 4.0 * phi[3])
        self.f2 = h * (phi[2] - 2.0 * phi[3])
        self.f3 = h * (4.0 * phi[3] - phi[2])

    def advance(self, rate, y: np.ndarray) -> np.ndarray:
        """``substeps`` steps of h from y; ``rate(y)`` is f(y) with the inputs held."""
        jac = self.jac

        def remainder(u):
            return rate(self.rest + u) - jac @ u

        u = y - self.rest
        for _ in range(self.substeps):
            n_u = remainder(u)
            a = self.e_half @ u + self.q @ n_u
            n_a = remainder(a)
            b = self.e_half @ u + self.q @ n_a
            n_b = remainder(b)
            c = self.e_half @ a + self.q @ (2.0 * n_b - n_u)
            n_c = remainder(c)
            u = self.e @ u + self.f1 @ n_u + 2.0 * self.f2 @ (n_a + n_b) + self.f3 @ n_c
        return self.rest + u


def _rigid_jacobian(loop: CartesianLoop) -> np.ndarray:
    """d(q, q')'/d(q, q') of the rigid plant at rest under the PD, set-point held."""
    n = loop.n
    jac = np.zeros((2 * n, 2 * n))
    jac[:n, n:] = np.eye(n)
    jac[n:] = loop.rest_blocks().ddq[:, :2 * n]
    return jac


def _phi_functions(a: np.ndarray, order: int) -> list:
    """[phi_0(a), ..., phi_order(a)], phi_0 = e^a, phi_k(a) = sum_j a^j / (j + k)!, from one
    exponential of the block matrix [[a, I, 0..], [0, 0, I, ..], ..., [0 ... 0]]."""
    n = a.shape[0]
    block = np.zeros(((order + 1) * n, (order + 1) * n))
    block[:n, :n] = a
    for k in range(order):
        block[k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = np.eye(n)
    top = expm(block)[:n]
    return [top[:, k * n:(k + 1) * n] for k in range(order + 1)]


def _check_budget(plant: SampledPlant, periods: int) -> None:
    """ResourceError before the run where the plant's Runge-Kutta substeps over every period
    would pass MAX_RHS evaluations (a fast plant under a long period)."""
    per_period = (4 * plant.exponential.substeps if plant.exponential is not None
                  else 4 * plant.substeps * plant.pd_steps)
    if per_period * max(periods, 1) > MAX_RHS:
        raise ResourceError(
            f"case key 'implementation.sample_time' = {plant.period:g} s: the sampled "
            f"simulation would need {per_period * periods:.3g} plant evaluations ({periods} "
            f"periods of {per_period} each: the fastest plant mode takes {plant.substeps} "
            f"Runge-Kutta substeps per PD step); the limit is {MAX_RHS}. Shorten "
            "load.duration or the sample time", key="implementation.sample_time")


def simulate_sampled(loop: CartesianLoop, implementation, load: LoadStep,
                     axes: tuple[str, ...], base=None, force=None, seconds: float | None = None,
                     progress=None) -> SimulationResult:
    """Run the sampled loop from rest under ``load`` (see the module docstring) on a base
    part (default rigid) with an environment's wrench ``force(y)`` (default none); it stops
    after ``seconds`` of wall clock (default MAX_SIMULATION_SECONDS); ``progress(t,
    duration)`` hears the simulated time every 64 periods."""
    seconds = MAX_SIMULATION_SECONDS if seconds is None else seconds
    controller = AdmittanceController(loop, implementation)
    plant = SampledPlant(loop, implementation, base, force)
    steps = int(round(load.duration / implementation.sample_time))
    _check_budget(plant, steps)
    force = np.asarray(load.force, dtype=float)
    y = plant.rest()
    rest = np.concatenate([y, loop.x0, np.zeros(loop.m)])
    rows, diverged_at, message = [], None, "finished"
    started = time.perf_counter()
    for k in range(steps + 1):
        t = k * implementation.sample_time
        f = force if t >= load.step_time else np.zeros_like(force)
        state = np.concatenate([y, controller.x_d, controller.dx_d])
        if not np.all(np.isfinite(state)) or np.max(np.abs(state - rest)) > DIVERGENCE_NORM:
            diverged_at, message = t, f"diverged at t = {t:.6g} s: the state left every bound"
            break
        try:
            f_b = plant.measure(y, controller.q_d, controller.dq_d, f)
            rows.append((t, state, plant.base.pose(y), controller.x_d.copy(), f_b))
            if k == steps:
                break
            controller.step(f_b, plant.base.joints(y)[0])
        except FtsError as err:
            diverged_at, message = t, f"diverged at t = {t:.6g} s: {err}"
            break
        y = plant.advance(t, y, controller.q_d, controller.dq_d, f)
        if plant.count > MAX_RHS:
            diverged_at, message = t, (f"stopped at t = {t:.6g} s: no result within {MAX_RHS} "
                                       "right-hand-side evaluations")
            break
        if k % 64 == 0 and progress is not None:
            progress(t, load.duration)
        if time.perf_counter() - started > seconds:
            diverged_at, message = t, (f"stopped at t = {t:.6g} s: no result within "
                                       f"{seconds:g} s of wall clock (--max-seconds)")
            break
    elapsed = time.perf_counter() - started
    t_out = np.array([r[0] for r in rows])
    desired = loop.x0 + desired_response(loop.impedance, force, t_out - load.step_time)
    desired[t_out < load.step_time] = loop.x0
    columns = [np.array([r[i] for r in rows]) for i in range(1, 5)]
    return SimulationResult(t_out, *columns, desired, loop.x0, axes, diverged_at is None,
                            message, diverged_at, plant.count, elapsed)
