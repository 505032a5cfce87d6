"""The continuous plant with the discrete AdmittanceController: what runs on a robot.

Each period: F_b is measured on the plant with the set-point (or, with a sampled PD, the
torque) held so far, the controller steps once, and the plant is integrated over the period
with the new set-point held; a sampled PD recomputes its torque from the measured joints every
``pd_sample_time`` and holds it. Samples are taken at the controller's instants.

Integration between samples, under the continuous PD without an environment: exponential
steps (Cox and Matthews' ETDRK4, ExponentialSteps), the linear part e^{hJ} exactly and the
remainder f - J (y - y_L) to fourth order:
- rigid base: J the closed-form Jacobian at rest, steps of at most RIGID_EXPONENTIAL_REACH /
  |lambda| for its fastest mode (paper-L at 1 ms and the panda at 0.46 ms: one step of four
  evaluations per period, against two Runge-Kutta substeps (eight) before; 0.5 s of
  paper-L within 1.5e-9 m of Runge-Kutta at a tenth of the step, where the two substeps
  were within 2.5e-8 m; the whole 3 s within 1.3e-8 m and 2.0e-6 N of Runge-Kutta at a
  twentieth). The step works on the accelerations alone (ExponentialSteps ``rows``: the
  rows dq/dt = q' are J's own, so the remainder is zero there), the rate is q'' alone with
  the set-point held (CartesianLoop.held_accelerations), and the state the F_b reading was
  taken at gives the sample's pose and the period's first stage from the same terms
  (CartesianLoop.plant_at). Fewer stages were measured and cost accuracy: over paper-L's
  3 s at 1 ms, Cox and Matthews' ETD3RK (three evaluations) lands 1.6e-7 m from that
  reference and ETD2RK (two) 5.2e-5 m, against ETDRK4's 1.3e-8 m;
- compliant sensor: its stiff, lightly damped modes ring at every set-point step, and how they
  ring depends on the configuration (the sensor's spring force times d M^-1/dq), so the
  Jacobian at rest leaves a remainder that oscillates at the sensor's rate. J is instead taken
  at the current state by forward differences every RELINEARIZE_PERIODS periods, and the
  steps follow the rigid arm's rates (EXPONENTIAL_REACH): paper-L on a 1e7 N/m sensor takes
  6.4 evaluations per period (one step of four, the Jacobian's 12 spread over 5 periods)
  instead of 36, and over 1 s lands 3.0e-8 m from the old steps at a quarter of their step
  (the old steps: 3.6e-8 m; the loop at 1 ms is 6.8 % from its sample-time limit, so every
  route's error grows over the run). The sensor's reading F_b = K_s xi + D_s xi' needs no
  evaluation (CompliantBase.reading).
Elsewhere (a sampled PD, an environment) classical Runge-Kutta in substeps of at most
RK4_REACH / |lambda| for the plant's fastest rest eigenvalue (truncation below 1e-6 per step
on that strongly damped mode, far less on the slow ones).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import expm

from fts_analysis.case.limits import MAX_SIMULATION_SECONDS
from fts_analysis.errors import ResourceError
from fts_analysis.loops.cartesian import CartesianLoop, central_differences
from fts_analysis.loops.composed import RigidBase
from fts_analysis.loops.controller import AdmittanceController
from fts_analysis.simulation.continuous import (
    DIVERGENCE_NORM,
    LOOP_FAILURES,
    MAX_RHS,
    LoadStep,
    SimulationResult,
    desired_response,
    failure_reason,
)

RK4_REACH = 0.2  # |lambda| h of the fastest plant mode per Runge-Kutta substep
# |lambda| h of the rigid arm's fastest mode per exponential step on a rigid base (the rest
# Jacobian): paper-L at 1 ms takes one step (|lambda| T = 0.34), within 1.5e-9 m over 0.5 s of
# Runge-Kutta at a tenth of the step (the two Runge-Kutta substeps: 2.5e-8 m)
RIGID_EXPONENTIAL_REACH = 0.5
# the same on a compliant sensor, with J refreshed at the current state every
# RELINEARIZE_PERIODS periods: paper-L on a 1e7 N/m sensor at 1 ms, 0.2 s, one step per period,
# J every period: 1.3e-9 m from ETDRK4 at a quarter of the shipped step about the rest
# Jacobian (which was within 1.5e-9 m); every 5: 1.9e-9 m; every 20: 1.4e-8 m
EXPONENTIAL_REACH = 0.5
RELINEARIZE_PERIODS = 5
FD_STEP = 1e-7  # forward-difference step of the refreshed Jacobian [rad, m, rad/s, m/s]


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
        self._measured = None  # (y, *base.plant_at(y)) of the last measure (exponential, rigid)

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
        """The exponential steps under the continuous PD with no environment (see the
        module): ExponentialSteps about the rest Jacobian on a rigid base, RelinearizedSteps
        on a compliant one; None (Runge-Kutta) elsewhere."""
        if self.force is not None or self.sampled_pd:
            return None
        rigid = _rigid_jacobian(self.loop)
        slow = float(np.abs(np.linalg.eigvals(rigid)).max())
        if isinstance(self.base, RigidBase):
            substeps = max(1, int(np.ceil(slow * self.period / RIGID_EXPONENTIAL_REACH)))
            return ExponentialSteps(rigid, self.base.rest(), self.period / substeps, substeps,
                                    slice(self.n, 2 * self.n))
        substeps = max(1, int(np.ceil(slow * self.period / EXPONENTIAL_REACH)))
        return RelinearizedSteps(self.period / substeps, substeps, RELINEARIZE_PERIODS)

    def _total(self, y, f):
        return f if self.force is None else f + self.force(y)

    def rest(self) -> np.ndarray:
        return self.base.rest()

    def measure(self, y: np.ndarray, q_d, dq_d, f) -> np.ndarray:
        """F_b now, with the set-point (or the torque) held so far."""
        if self.sampled_pd:
            return self.base.reading_under_torque(y, self.held, self._total(y, f))
        if isinstance(self.exponential, ExponentialSteps) and isinstance(self.base, RigidBase):
            # the plant at y, kept for the pose and the first stage of the period from here
            self._measured = y, *self.base.plant_at(y)
            return self._measured[1](q_d, dq_d, f)[1]
        return self.base.reading(y, q_d, dq_d, self._total(y, f))

    def pose(self, y: np.ndarray) -> np.ndarray:
        """The pose (m,) at y (from the terms of the last measure where it was at y)."""
        if self._measured is not None and self._measured[0] is y:
            return self._measured[2]
        return self.base.pose(y)

    def advance(self, t: float, y: np.ndarray, q_d, dq_d, f) -> np.ndarray:
        """The plant state one controller period later."""
        steps = self.exponential
        if isinstance(steps, ExponentialSteps):
            first = None
            if self._measured is not None and self._measured[0] is y:  # measured here
                first = self._measured[1](q_d, dq_d, f)[0]
                self.count += 1
            before = steps.evaluations
            y = steps.advance(self._held_rate(q_d, dq_d, f), y, first)
            self.count += steps.evaluations - before
            return y
        if steps is not None:  # RelinearizedSteps
            before = steps.count()
            y = steps.advance(self._held_rate(q_d, dq_d, f), y)
            self.count += steps.count() - before
            return y
        if not self.sampled_pd:
            return self._runge_kutta(self._held_setpoint, t, y, self.period, (q_d, dq_d, f))
        step = self.period / self.pd_steps
        for j in range(self.pd_steps):
            q, dq = self.base.joints(y)
            self.held = self.loop.joint_torque(q, dq, q_d, dq_d)
            y = self._runge_kutta(self._held_torque, t + j * step, y, step, (self.held, f))
        return y

    def _held_rate(self, q_d, dq_d, f):
        """The exponential steps' ``rate(y)`` with the set-point (q_d, q_d') and the load
        held: q'' alone on a rigid base (ExponentialSteps' ``rows``), y' on a compliant one."""
        if isinstance(self.base, RigidBase):
            return self.base.held_accelerations(q_d, dq_d, f)
        return lambda y: self.base.response(y, q_d, dq_d, f)[0]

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
    order, so the step follows the arm's own rates instead of the sensor's.

    ``rows``: the rows of f that are not linear in y (default all). On a rigid base
    y = (q, q') and f = (q', q''): the first half is J's own rows [0 I] exactly, so N is zero
    there, ``rate`` returns q'' alone and every product takes the phi functions' columns of the
    acceleration rows (6 x 3 on the 3-link arm instead of 6 x 6). The same step, in fewer
    operations.
    """

    def __init__(self, jac: np.ndarray, rest: np.ndarray, h: float, substeps: int,
                 rows: slice = slice(None)) -> None:
        self.jac, self.rest, self.substeps = jac[rows], rest, substeps
        phi, half = _phi_functions_and_halves(h * jac, 3)
        e, e_half, q = phi[0], half[0], 0.5 * h * half[1][:, rows]
        # Cox and Matthews' weights of (n_u, n_a, n_b, n_c) in the new state (n_a and n_b
        # share theirs: 2 h (phi_2 - 2 phi_3) times n_a + n_b)
        f1 = h * (phi[1] - 3.0 * phi[2] + 4.0 * phi[3])[:, rows]
        f2 = 2.0 * h * (phi[2] - 2.0 * phi[3])[:, rows]
        f3 = h * (4.0 * phi[3] - phi[2])[:, rows]
        self.weights = np.hstack([f1, f2, f2, f3])
        # in y itself: N(y) = f(y) - J y + J y_r, and e^{sJ} (y - y_r) + y_r = e^{sJ} y + c_s;
        # one product gives (e^{hJ/2} y + c_{h/2}, e^{hJ} y + c_h, J y - J y_r)
        self.jac_rest = self.jac.dot(rest)
        self.start = np.vstack([e_half, e, self.jac])
        self.start_shift = np.concatenate([rest - e_half.dot(rest), rest - e.dot(rest),
                                           -self.jac_rest])
        # stage c = c_{h/2} + e^{hJ/2} a + Q (2 n_b - n_u), a = e^{hJ/2} y + c_{h/2} + Q n_u:
        # since e^{hJ/2} c_{h/2} + c_{h/2} = c_h, c = (e^{hJ} y + c_h) + G n_u + 2 Q n_b
        self.q, self.q_twice, self.g = q, 2.0 * q, e_half.dot(q) - q
        k = self.jac.shape[0]
        self.remainders = np.empty(4 * k)  # (n_u, n_a, n_b, n_c), and views of each
        self.parts = tuple(self.remainders[i * k:(i + 1) * k] for i in range(4))
        self.evaluations = 0  # of ``rate``, over every call of advance

    def advance(self, rate, y: np.ndarray, first: np.ndarray | None = None) -> np.ndarray:
        """``substeps`` steps of h from y; ``rate(y)`` is f(y)[rows] with the inputs held;
        ``first``: that at y where the caller has it already. (ndarray.dot and stacked
        matrices throughout: on these sizes a NumPy call's own cost is most of a product's.)"""
        jac, jac_rest, q, remainders = self.jac, self.jac_rest, self.q, self.remainders
        n_u, n_a, n_b, n_c = self.parts
        for i in range(self.substeps):
            start = self.start.dot(y)
            start += self.start_shift
            half_y, full_y, jac_y = start[:y.size], start[y.size:2 * y.size], start[2 * y.size:]
            if i == 0 and first is not None:
                np.subtract(first, jac_y, out=n_u)
            else:
                np.subtract(rate(y), jac_y, out=n_u)
                self.evaluations += 1
            a = half_y + q.dot(n_u)
            np.subtract(rate(a), jac.dot(a), out=n_a)
            n_a += jac_rest
            b = half_y + q.dot(n_a)
            np.subtract(rate(b), jac.dot(b), out=n_b)
            n_b += jac_rest
            c = full_y + self.g.dot(n_u) + self.q_twice.dot(n_b)
            np.subtract(rate(c), jac.dot(c), out=n_c)
            n_c += jac_rest
            self.evaluations += 3
            y = full_y + self.weights.dot(remainders)
        return y


class RelinearizedSteps:
    """ExponentialSteps about the Jacobian at the current state, refreshed every ``every``
    periods by forward differences (the state's size in evaluations; f(y) there is the first
    stage of the same period's step)."""

    def __init__(self, h: float, substeps: int, every: int) -> None:
        self.h, self.substeps, self.every = h, substeps, every
        self.periods, self.steps, self.evaluations = 0, None, 0

    def advance(self, rate, y: np.ndarray) -> np.ndarray:
        first = None
        if self.periods % self.every == 0:
            first = rate(y)
            jac = np.empty((y.size, y.size))
            for k in range(y.size):
                shifted = y.copy()
                shifted[k] += FD_STEP
                jac[:, k] = (rate(shifted) - first) / FD_STEP
            self.evaluations += 1 + y.size + (0 if self.steps is None else
                                              self.steps.evaluations)
            self.steps = ExponentialSteps(jac, y.copy(), self.h, self.substeps)
        self.periods += 1
        return self.steps.advance(rate, y, first)

    def count(self) -> int:
        """Evaluations of ``rate`` so far."""
        return self.evaluations + (0 if self.steps is None else self.steps.evaluations)


def _rigid_jacobian(loop: CartesianLoop) -> np.ndarray:
    """d(q, q')'/d(q, q') of the rigid plant at rest under the PD, set-point held."""
    n = loop.n
    jac = np.zeros((2 * n, 2 * n))
    jac[:n, n:] = np.eye(n)
    jac[n:] = loop.rest_blocks().ddq[:, :2 * n]
    return jac


def _phi_functions_and_halves(a: np.ndarray, order: int) -> tuple[list, list]:
    """([phi_0(a), ..., phi_order(a)], [phi_0(a/2), ..., phi_order(a/2)]) from one
    exponential: with B the block matrix of ``_phi_functions``, the top block row of e^{B/2}
    is [phi_0(a/2), phi_1(a/2) / 2, ..., phi_k(a/2) / 2^k], and e^B = (e^{B/2})^2."""
    n = a.shape[0]
    half = expm(_phi_block(a, order) / 2.0)
    top = half[:n]
    full = top @ half
    return ([full[:, k * n:(k + 1) * n] for k in range(order + 1)],
            [top[:, k * n:(k + 1) * n] * 2.0 ** k for k in range(order + 1)])


def _phi_block(a: np.ndarray, order: int) -> np.ndarray:
    n = a.shape[0]
    block = np.zeros(((order + 1) * n, (order + 1) * n))
    block[:n, :n] = a
    for k in range(order):
        block[k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = np.eye(n)
    return block


def _phi_functions(a: np.ndarray, order: int) -> list:
    """[phi_0(a), ..., phi_order(a)], phi_0 = e^a, phi_k(a) = sum_j a^j / (j + k)!, from one
    exponential of the block matrix [[a, I, 0..], [0, 0, I, ..], ..., [0 ... 0]]."""
    n = a.shape[0]
    top = expm(_phi_block(a, order))[:n]
    return [top[:, k * n:(k + 1) * n] for k in range(order + 1)]


def _check_budget(plant: SampledPlant, periods: int) -> None:
    """ResourceError before the run where the plant's Runge-Kutta substeps over every period
    would pass MAX_RHS evaluations (a fast plant under a long period)."""
    exponential = plant.exponential
    per_period = 4 * plant.substeps * plant.pd_steps
    if isinstance(exponential, ExponentialSteps):
        per_period = 4 * exponential.substeps
    elif exponential is not None:  # RelinearizedSteps: its Jacobians spread over the periods
        size = plant.rest().size
        per_period = 4 * exponential.substeps + int(np.ceil(size / exponential.every))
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
    unloaded = np.zeros_like(force)
    y = plant.rest()
    rest = np.concatenate([y, loop.x0, np.zeros(loop.m)])
    rows, diverged_at, message = [], None, "finished"
    started = time.perf_counter()
    for k in range(steps + 1):
        t = k * implementation.sample_time
        f = force if t >= load.step_time else unloaded
        state = np.concatenate([y, controller.x_d, controller.dx_d])
        if not np.abs(state - rest).max() <= DIVERGENCE_NORM:  # beyond, or not finite
            diverged_at, message = t, f"diverged at t = {t:.6g} s: the state left every bound"
            break
        try:
            f_b = plant.measure(y, controller.q_d, controller.dq_d, f)
            rows.append((t, state, plant.pose(y), controller.x_d.copy(), f_b))
            if k == steps:
                break
            controller.step(f_b, plant.base.joints(y)[0])
            y = plant.advance(t, y, controller.q_d, controller.dq_d, f)
        except LOOP_FAILURES as err:
            diverged_at, message = t, f"diverged at t = {t:.6g} s: {failure_reason(err)}"
            break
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
