"""The linear model of a loop as it runs, and its step and frequency responses.

A ``LinearModel`` is x = C X with X' = A X + B F (continuous, ``period`` None) or
X_{k+1} = A X_k + B F_k (the exact discrete model of a sampled loop, F held over a period).
It is built from the loop's own linearizations (CartesianLoop.linearize_at_rest,
analysis.sampled.discrete_system, the compliant or the [plant] loop), never re-derived.
Step responses are exact at their samples: the recurrence of the zero-order-hold
discretization over the output spacing (one matrix exponential, not one per sample).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from fts_analysis.analysis.compliance import compliant_plant
from fts_analysis.analysis.judging import STEP_SAMPLES
from fts_analysis.analysis.linear import eigenvalues_of, hurwitz_rows
from fts_analysis.analysis.result import FrequencyResponse
from fts_analysis.analysis.sampled import discrete_system
from fts_analysis.analysis.shift_reduction import discrete_response
from fts_analysis.loops.compliant import compliant_loop
from fts_analysis.numerics.flow import blocked_orbit, second_order_matrix, zero_order_hold

UNIT_CIRCLE_TOLERANCE = 1e-9
MAX_SAMPLED_POINTS = 20000  # a sampled response longer than this is output every s-th sample


@dataclass(frozen=True)
class LinearModel:
    """A loop's linear model; a (N, N), b (N, m) load input, c (m, N) pose output.

    ``desired_input`` (m, m) maps the load to the task-space force the desired impedance
    (19) feels (J^-T tau_ext,m at q0, least squares on a redundant arm: the load itself at
    the tip).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    period: float | None
    label: str
    axes: tuple
    impedance: object
    desired_input: np.ndarray

    @property
    def m(self) -> int:
        return self.c.shape[0]

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``a``, computed once per model (read-only: the checks, the views
        and the decay rates all read them; a sampled map with a long delay line is 200 states)."""
        return eigenvalues_of(self.a)

    @property
    def stable(self) -> bool:
        values = self.eigenvalues
        if self.period is None:
            return bool(hurwitz_rows(values))
        return bool(np.abs(values).max() < 1.0 - UNIT_CIRCLE_TOLERANCE)

    def decay_rates(self) -> np.ndarray:
        """Decay rate of every mode [1/s]: -Re(lambda), or -ln|z| / T (inf for z = 0)."""
        values = self.eigenvalues
        if self.period is None:
            return -values.real
        with np.errstate(divide="ignore"):
            return -np.log(np.abs(values)) / self.period


def desired_model(impedance) -> LinearModel:
    """The desired impedance (19) Lambda_d x'' + D_d x' + K_d x = F as a LinearModel."""
    inverse = np.linalg.inv(np.atleast_2d(impedance.inertia))
    m = inverse.shape[0]
    a = second_order_matrix(impedance.inertia, impedance.damping, impedance.stiffness)
    b = np.vstack([np.zeros((m, m)), inverse])
    c = np.hstack([np.eye(m), np.zeros((m, m))])
    return LinearModel(a, b, c, None, "desired impedance (19)", tuple(range(m)), impedance,
                       np.eye(m))


@dataclass(frozen=True)
class StepResponse:
    """Pose offsets under a load step at t = 0: t (N,), achieved and desired (N, m)."""

    t: np.ndarray
    achieved: np.ndarray
    desired: np.ndarray
    desired_static: np.ndarray
    label: str


def _recurrence(phi: np.ndarray, gamma: np.ndarray, c: np.ndarray, steps: int) -> np.ndarray:
    """c X_k for k = 0..steps of X_{k+1} = phi X_k + gamma, X_0 = 0; shape (steps + 1, m).

    On the augmented state (X, 1), whose map is [[phi, gamma], [0, 1]], by
    simulation.blocked_orbit (a block of states from its first by one product); the same
    states as the step-by-step recurrence to round-off.
    """
    size = phi.shape[0]
    step = np.zeros((size + 1, size + 1))
    step[:size, :size], step[:size, size], step[size, size] = phi, gamma, 1.0
    state = np.zeros(size + 1)
    state[size] = 1.0
    return blocked_orbit(step, state, steps + 1)[:, :size] @ c.T


def _strided(phi: np.ndarray, gamma: np.ndarray, stride: int):
    """(phi^s, (phi^(s-1) + ... + I) gamma): ``stride`` steps of the recurrence at once."""
    size = phi.shape[0]
    block = np.zeros((size + 1, size + 1))
    block[:size, :size], block[:size, size] = phi, gamma
    block[size, size] = 1.0
    power = np.linalg.matrix_power(block, stride)
    return power[:size, :size], power[:size, size]


def step_responses(model: LinearModel, force: np.ndarray, horizon: float) -> StepResponse:
    """The model's and the desired impedance's step responses to ``force`` over ``horizon``.

    Continuous: STEP_SAMPLES + 1 samples; sampled: every sample (every s-th beyond
    MAX_SAMPLED_POINTS). Both are exact at their samples for a load held from t = 0.
    """
    force = np.asarray(force, dtype=float)
    if model.period is None:
        steps, spacing = STEP_SAMPLES, horizon / STEP_SAMPLES
        phi, gamma = zero_order_hold(model.a, (model.b @ force)[:, None], spacing)
        gamma = gamma[:, 0]
    else:
        samples = max(1, int(np.ceil(horizon / model.period)))
        stride = max(1, int(np.ceil(samples / MAX_SAMPLED_POINTS)))
        steps, spacing = int(np.ceil(samples / stride)), stride * model.period
        phi, gamma = _strided(model.a, model.b @ force, stride)
    desired = desired_model(model.impedance)
    task_force = model.desired_input @ force
    phi_d, gamma_d = zero_order_hold(desired.a, (desired.b @ task_force)[:, None], spacing)
    achieved = _recurrence(phi, gamma, model.c, steps)
    wanted = _recurrence(phi_d, gamma_d[:, 0], desired.c, steps)
    static = np.linalg.solve(np.atleast_2d(model.impedance.stiffness), task_force)
    return StepResponse(np.arange(steps + 1) * spacing, achieved, wanted, static, model.label)


def sampled_frequency_response(model: LinearModel, points: int = 400) -> FrequencyResponse:
    """x_i/F_i of the sampled loop, C (e^{jwT} I - Phi)^-1 Gamma, up to Nyquist pi/T, per
    axis, next to the desired (Lambda_d s^2 + D_d s + K_d)^-1 at s = jw."""
    period = model.period
    nyquist = np.pi / period
    rates = np.abs(desired_model(model.impedance).eigenvalues)
    omega = np.logspace(np.log10(rates.min()) - 2.0, np.log10(nyquist), points)
    z = np.exp(1j * omega * period)

    g = discrete_response(model.a, model.b, model.c, z)  # the delay line eliminated exactly
    imp = model.impedance
    s = 1j * omega[:, None, None]
    desired = np.linalg.inv(np.atleast_2d(imp.inertia) * s**2 + np.atleast_2d(imp.damping) * s
                            + np.atleast_2d(imp.stiffness)) @ model.desired_input
    return FrequencyResponse(omega, np.diagonal(g, axis1=1, axis2=2),
                             np.diagonal(desired, axis1=1, axis2=2), tuple(model.axes))


def _pose_rows(jacobian: np.ndarray, size: int, offset: int = 0) -> np.ndarray:
    """C (m, size) with dx = J dq, dq at columns offset..offset + n."""
    c = np.zeros((jacobian.shape[0], size))
    c[:, offset:offset + jacobian.shape[1]] = jacobian
    return c


def loop_models(loop, case, a: np.ndarray, b: np.ndarray) -> tuple[LinearModel, LinearModel]:
    """(the continuous loop at rest, the loop as it runs) as LinearModels.

    As it runs: the exact discrete model with [implementation] (labelled "sampled loop"; the
    first is then the "ideal continuous loop"), on the compliant sensor's plant where there is
    a [sensor] too (the plant hardware.py's sampled_stable decides on); the loop on the
    compliant sensor with [sensor] alone, the loop on the plant at its own unloaded
    equilibrium with [plant], else the continuous loop itself.
    """
    q0 = loop.q0
    kin = loop.model.kinematics(q0)
    jacobian = kin.jacobian
    _, t_m = loop.wrench_maps(q0)
    common = {"axes": tuple(case.axes), "impedance": loop.impedance,
              # J^-T tau_ext,m; on a redundant arm (J is m x n) the least-squares J^#T
              "desired_input": np.linalg.lstsq(jacobian.T, t_m, rcond=None)[0]}
    label = ("ideal continuous loop" if case.implementation is not None
             else "continuous loop")
    ideal = LinearModel(a, b, _pose_rows(jacobian, a.shape[0]), None, label, **common)
    compliant = None
    if case.kind != "one-dof":
        compliant = compliant_loop(case, loop)
    if case.implementation is not None:
        return ideal, _sampled_model(loop, kin, case.implementation, compliant, common)
    if compliant is not None:
        a_c, b_c = compliant.linearize_at_rest()
        return ideal, LinearModel(a_c, b_c, _compliant_rows(loop, kin, a_c.shape[0]), None,
                                  "loop on the compliant sensor", **common)
    if loop.has_model_error:
        zeros = np.zeros(loop.m)
        z_eq = loop.equilibrium(zeros)
        a_p, b_p = loop.linearize(z_eq, zeros)
        c = _pose_rows(loop.model.kinematics(loop.split(z_eq)[0]).jacobian, a_p.shape[0])
        return ideal, LinearModel(a_p, b_p, c, None, "loop on the [plant]", **common)
    return ideal, ideal


def _sampled_model(loop, kin, implementation, compliant, common: dict) -> LinearModel:
    """The exact discrete loop; on a compliant sensor its plant states (xi, q, xi', q') lead
    the state, as sampled.discrete_system orders them. ``kin``: the kinematics at q0."""
    period = implementation.sample_time
    if compliant is None:
        phi, gamma = discrete_system(loop, implementation)
        return LinearModel(phi, gamma, _pose_rows(kin.jacobian, phi.shape[0]), period,
                           f"sampled loop (T = {period:g} s)", **common)

    phi, gamma = discrete_system(loop, implementation, plant=compliant_plant(compliant))
    return LinearModel(phi, gamma, _compliant_rows(loop, kin, phi.shape[0]), period,
                       f"sampled loop on the compliant sensor (T = {period:g} s)", **common)


def _compliant_rows(loop, kin, size: int) -> np.ndarray:
    """C on (xi, q, ...): the pose moves with the base's deflection xi and with dq."""
    c = _pose_rows(kin.jacobian, size, offset=loop.m)
    c[:, :loop.m] = kin.base_jacobian
    return c
