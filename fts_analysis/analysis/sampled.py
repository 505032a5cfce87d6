"""Linear analysis of the sampled-data loop that AdmittanceController and the plant form.

State at sample k: plant (dq, dq'), admittance s = (e, e'), filter sections, delay line.
One period, exactly as the controller and the continuous plant run it:
  F_b,k    = C_z z_k + C_s s_k                 (measured with the set-point held from s_k)
  y_k      = filter(F_b,k);  used_k = y_{k-d}  (d = delay)
  s_{k+1}  = Phi_a s_k + Gamma_a J_b^-T (used_k + G_b J^-1 e_k)
  z_{k+1}  = Phi_p z_k + Gamma_p s_{k+1}       (plant + PD over T, set-point held: exact ZOH)
The margins are the first loss of stability: the largest delay and the largest sample period
such that every smaller one keeps every eigenvalue inside the unit circle (stability is not
monotone in either: a scan, then bisection for the period). The scans decide a long delay
line's maps by the winding count of analysis/delay_count.py (from the 2 n + 2 m + filter core;
a count of 0 proves stability, and the dense eigenvalues decide where it is undecided or
counts roots outside); the case's own map takes the eigenvalues.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Callable

import numpy as np

from fts_analysis.analysis.checks import Check, capped_margin
from fts_analysis.analysis.delay_count import delay_core, stable_at_delay
from fts_analysis.analysis.linear import eigenvalues_of
from fts_analysis.analysis.margins import first_loss
from fts_analysis.case.sections import Implementation
from fts_analysis.errors import CaseError
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.controller import admittance_matrices, filter_pole
from fts_analysis.numerics.flow import zero_order_hold

UNIT_CIRCLE_TOLERANCE = 1e-9
COUNTED_FROM = 75  # states from which a scan counts windings (dense eigvals: 0.8 ms at 72,
                   # 4 ms at 96)
TRUSTED_FROM = 400  # states from which a count that finds roots outside is taken as it is:
# the eigenvalues cost 0.1 s at 400 states and 3 s at 1224 (arm6, 200 samples of delay), the
# count a few ms; it may read a cluster of roots just inside the circle as outside, so a
# margin then errs low (a lower bound), never high
MAX_DELAY = 200  # samples searched for the delay margin (eigenvalues of a matrix growing with it)
MAX_PERIOD = 1.0  # [s] searched for the sample-period margin
SCAN_RATIO = 1.02  # sample-period scan step: a stable pocket narrower than 2% may be missed


@dataclass(frozen=True)
class SampledVerdict:
    """Discrete eigenvalues and margins; None where a margin search found no bound."""

    eigenvalues: np.ndarray
    stable: bool
    largest_delay: int | None
    largest_period: float | None
    checks: tuple

    def to_json_dict(self, implementation: Implementation) -> dict:
        return {"sample_time": implementation.sample_time, "delay": implementation.delay,
                "filter_cutoff": implementation.filter_cutoff,
                "filter_order": implementation.filter_order,
                "max_abs_eigenvalue": float(np.abs(self.eigenvalues).max()),
                "largest_delay": self.largest_delay,
                "largest_sample_time": self.largest_period}


def discrete_matrix(loop: CartesianLoop, implementation: Implementation,
                    plant=None) -> np.ndarray:
    """The one-period transition matrix of the sampled loop's linearization at rest."""
    return discrete_system(loop, implementation, plant=plant)[0]


@dataclass(frozen=True)
class PeriodParts:
    """What one period's transition needs besides the filter and the delay: the rest blocks,
    the zero-order holds of plant and admittance over the period and, with a sampled PD, its
    plant. The delay scan reuses them whole; the period scan reuses the rest blocks.
    ``plant`` (PlantLinear, or None for the rigid base) is the base part whose states the
    plant's hold propagates and whose reading F_b the controller samples."""

    blocks: object
    phi_p: np.ndarray
    gamma_p: np.ndarray
    gamma_f: np.ndarray
    phi_a: np.ndarray
    gamma_a: np.ndarray
    pd_plant: object
    plant: object = None


def period_parts(loop: CartesianLoop, implementation: Implementation, blocks=None,
                 environment_rows: np.ndarray | None = None, pieces=None,
                 plant=None) -> PeriodParts:
    """The PeriodParts of ``implementation``; arguments as for discrete_system."""
    n, m, period = loop.n, loop.m, implementation.sample_time
    blocks = loop.rest_blocks() if blocks is None else blocks
    pd_plant = (_sampled_pd_plant(loop, blocks, implementation, environment_rows, pieces)
                if implementation.pd_sample_time is not None else None)
    plant_a = np.zeros((2 * n, 2 * n))
    plant_a[:n, n:] = np.eye(n)
    plant_a[n:] = blocks.ddq[:, :2 * n]
    plant_b = np.vstack([np.zeros((n, 2 * m + m)),
                         np.hstack([blocks.ddq[:, 2 * n:], blocks.ddq_f])])
    if plant is not None:
        if pd_plant is not None:
            raise CaseError("[sensor] with implementation.pd_sample_time: the sampled PD on "
                            "the compliant base is simulated, not analysed yet")
        plant_a, plant_b = plant.a, np.hstack([plant.b_setpoint, plant.b_load])
    phi_p, gamma = zero_order_hold(plant_a, plant_b, period)
    phi_a, gamma_a = _admittance_hold(*(np.ascontiguousarray(x, dtype=float).tobytes() for x in
                                        (blocks.inertia, blocks.damping, blocks.stiffness)),
                                      m, period)
    return PeriodParts(blocks, phi_p, gamma[:, :2 * m], gamma[:, 2 * m:], phi_a, gamma_a,
                       pd_plant, plant)


@lru_cache(maxsize=64)
def _admittance_hold(inertia: bytes, damping: bytes, stiffness: bytes, m: int, period: float):
    """The admittance's zero-order hold (read-only arrays), memoized on its exact matrices: a
    scan over the environment or the delay changes the plant, never the admittance."""
    def matrix(data: bytes) -> np.ndarray:
        return np.frombuffer(data, dtype=float).reshape(m, m)

    held = zero_order_hold(*admittance_matrices(matrix(inertia), matrix(damping),
                                                matrix(stiffness)), period)
    for array in held:
        array.setflags(write=False)
    return held


def discrete_system(loop: CartesianLoop, implementation: Implementation, blocks=None,
                    environment_rows: np.ndarray | None = None, pieces=None,
                    parts: PeriodParts | None = None, plant=None):
    """(Phi, Gamma): X_{k+1} = Phi X_k + Gamma F_ext, F_ext (m,) held over the period.

    X = (dq, dq', [held torque with a sampled PD], e, e', filter sections, delay line newest
    first), as in the module docstring. ``blocks`` (default the loop's rest blocks) may carry
    a continuous environment (loops/environment.couple_blocks); a sampled PD then needs its
    rows F = -E z too, ``environment_rows`` (m, 2 n) on (dq, dq'); ``pieces`` (pd_pieces)
    spares scans re-evaluating the model; ``parts`` (period_parts of the same arguments) spare
    a delay or filter scan the period's discretization. ``plant`` (PlantLinear) replaces the
    rigid plant (dq, dq') by another base part's linearization (a compliant sensor:
    compliance.py); its states then lead X.
    """
    n, m = loop.n, loop.m
    if parts is None:
        parts = period_parts(loop, implementation, blocks, environment_rows, pieces, plant)
    blocks, pd_plant = parts.blocks, parts.pd_plant
    sampled_pd = implementation.pd_sample_time is not None
    phi_p, gamma_p, gamma_f = parts.phi_p, parts.gamma_p, parts.gamma_f
    phi_a, gamma_a = parts.phi_a, parts.gamma_a
    pole = filter_pole(implementation)
    sizes = state_sizes(loop, implementation, parts)
    sections, delay = sizes[3] // m, implementation.delay  # filter sections of m states each
    total = sum(sizes)
    # columns: every state, then every load component; propagate them all at once
    inputs = np.hstack([np.eye(total), np.zeros((total, m))])
    load = np.hstack([np.zeros((m, total)), np.eye(m)])
    z, torque, s, w, line = np.split(inputs, np.cumsum(sizes)[:-1])
    if sampled_pd:
        measured = pd_plant.wrench_z @ z + pd_plant.wrench_tau @ torque + pd_plant.wrench_f @ load
    elif parts.plant is not None:
        measured = parts.plant.c @ z + parts.plant.d_setpoint @ s + parts.plant.d_load @ load
    else:
        measured = (blocks.base_wrench[:, :2 * n] @ z + blocks.base_wrench[:, 2 * n:] @ s
                    + blocks.base_wrench_f @ load)
    new_w, value = [], measured
    for j in range(sections):
        section = pole * w[j * m:(j + 1) * m] + (1.0 - pole) * value
        new_w.append(section)
        value = section
    used = line[(delay - 1) * m:] if delay else value
    new_line = np.vstack([value, line[:(delay - 1) * m]]) if delay else line
    new_s = phi_a @ s + gamma_a @ (blocks.jb_inv_t @ (used + blocks.setpoint_gravity @ s[:m]))
    if sampled_pd:
        new_z = z
        for _ in range(implementation.pd_steps):
            torque = pd_plant.torque_z @ new_z + pd_plant.torque_s @ new_s
            new_z = pd_plant.phi @ new_z + pd_plant.gamma_tau @ torque + pd_plant.gamma_f @ load
        blocks_out = [new_z, torque]
    else:
        blocks_out = [phi_p @ z + gamma_p @ new_s + gamma_f @ load]
    full = np.vstack([*blocks_out, new_s, *new_w, new_line])
    return full[:, :total], full[:, total:]


@dataclass(frozen=True)
class _SampledPdPlant:
    phi: np.ndarray
    gamma_tau: np.ndarray
    gamma_f: np.ndarray
    torque_z: np.ndarray
    torque_s: np.ndarray
    wrench_z: np.ndarray
    wrench_tau: np.ndarray
    wrench_f: np.ndarray


def pd_pieces(loop: CartesianLoop) -> tuple:
    """The model's terms at rest that a sampled PD's plant needs (computed once per scan)."""
    kin, dyn = loop.model.terms(loop.q0, np.zeros(loop.n))
    t_b, t_m = loop.wrench_maps(loop.q0)
    return (kin, dyn, np.linalg.inv(dyn.mass), loop.joint_gravity_jacobian(loop.q0), t_b, t_m,
            loop.model.base_gravity_jacobian(loop.q0))


def _sampled_pd_plant(loop: CartesianLoop, blocks, implementation, environment_rows=None,
                      pieces=None) -> _SampledPdPlant:
    """The plant under a held torque over one PD period, linearized at rest.

    M dq'' = dtau - G dq + T_m dF (G = dg/dq: the compensation g(q) is held too), and the
    PD's torque at its instants, dtau = -P dq - D dq' + P J^-1 e + D J^-1 e' + G dq. An
    environment dF = -E (dq, dq') acts continuously on the plant and the sensor.
    """
    n, m = loop.n, loop.m
    kin, dyn, mass_inv, gravity, t_b, t_m, g_b = pieces or pd_pieces(loop)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -mass_inv @ gravity
    b = np.vstack([np.zeros((n, n + m)), np.hstack([mass_inv, mass_inv @ t_m])])
    if environment_rows is not None:
        a[n:] -= mass_inv @ t_m @ environment_rows
    phi, gamma = zero_order_hold(a, b, implementation.pd_sample_time)
    damping = loop.joint_damping(dyn.mass)
    j_inv = loop.setpoint_inverse(kin.jacobian)  # J^-1, or J^# of a redundant arm
    accel_z = np.hstack([-mass_inv @ gravity, np.zeros((n, n))])
    wrench_f = t_b - dyn.coupling @ mass_inv @ t_m
    wrench_z = -dyn.coupling @ accel_z + np.hstack([-g_b, np.zeros((m, n))])
    if environment_rows is not None:
        wrench_z = wrench_z - wrench_f @ environment_rows
    return _SampledPdPlant(
        phi=phi, gamma_tau=gamma[:, :n], gamma_f=gamma[:, n:],
        torque_z=np.hstack([-loop.p + gravity, -damping]),
        torque_s=np.hstack([loop.p @ j_inv, damping @ j_inv]),
        wrench_z=wrench_z, wrench_tau=-dyn.coupling @ mass_inv, wrench_f=wrench_f)


def spectral_radius(loop: CartesianLoop, implementation: Implementation,
                    parts: PeriodParts | None = None) -> float:
    matrix = discrete_system(loop, implementation, parts=parts)[0]
    return float(np.abs(np.linalg.eigvals(matrix)).max())


def is_stable(loop, implementation, parts: PeriodParts | None = None) -> bool:
    """The dense route: every eigenvalue of the map inside the circle (the reference)."""
    return spectral_radius(loop, implementation, parts) < 1.0 - UNIT_CIRCLE_TOLERANCE


def delay_test(loop: CartesianLoop, implementation: Implementation,
               parts: PeriodParts) -> Callable[[int], bool]:
    """d -> whether the map at a delay of d samples is stable, for the period of ``parts``.

    Maps of COUNTED_FROM states or more are decided by delay_count.stable_at_delay from the
    map at one sample of delay (built once, serving every d); smaller maps, and those the
    count leaves undecided or unstable, by is_stable. A count of 0 is trusted; one that
    is not may be a (near-)double root just inside the circle whose full turn fell between
    two grid points (two equal decoupled axes: a gantry), and an aliased cluster always
    counts as roots outside, so the eigenvalues decide every "unstable" of a map smaller than
    TRUSTED_FROM states; from there on (a long delay line, whose eigenvalues cost seconds)
    the count's "unstable" stands, and a margin errs low if at all."""
    core = []

    def stable_at(delay: int) -> bool:
        size = discrete_size(loop, implementation, parts) + loop.m * delay
        if size >= COUNTED_FROM and delay >= 1:
            if not core:
                one = discrete_system(loop, replace(implementation, delay=1), parts=parts)[0]
                core.append(delay_core(one, loop.m, 1.0 - UNIT_CIRCLE_TOLERANCE))
            counted = None if core[0] is None else stable_at_delay(core[0], delay)
            if counted or (counted is False and size >= TRUSTED_FROM):
                return bool(counted)
        return is_stable(loop, replace(implementation, delay=delay), parts)

    return stable_at


def state_sizes(loop: CartesianLoop, implementation: Implementation,
                parts: PeriodParts) -> list[int]:
    """The sizes of discrete_system's state blocks, in its order: plant, held torque (a
    sampled PD), admittance, filter sections, delay line."""
    pd = loop.n if implementation.pd_sample_time is not None else 0
    sections = implementation.filter_order if filter_pole(implementation) is not None else 0
    return [parts.phi_p.shape[0], pd, 2 * loop.m, loop.m * sections,
            loop.m * implementation.delay]


def discrete_size(loop: CartesianLoop, implementation: Implementation,
                  parts: PeriodParts) -> int:
    """States of the map without its delay line (discrete_system's order)."""
    return sum(state_sizes(loop, implementation, parts)[:-1])


def largest_stable_delay(stable_at, start: int, limit: int) -> int | None:
    """Largest d >= start with every delay start..d stable: a scan (stability is not
    monotone in the delay; paper-L at 1 kHz loses it at 20 samples and regains it at 21).
    None where every delay up to ``limit`` is stable."""
    for delay in range(start + 1, limit + 1):
        if not stable_at(delay):
            return delay - 1
    return None


def sampled_verdict(loop: CartesianLoop, implementation: Implementation,
                    plant=None) -> SampledVerdict:
    """Discrete stability at the case's implementation, the delay and period margins
    (``plant``: a compliant base's linearization in place of the rigid plant)."""
    pieces = pd_pieces(loop) if implementation.pd_sample_time is not None else None
    parts = period_parts(loop, implementation, pieces=pieces, plant=plant)
    eigenvalues = eigenvalues_of(discrete_system(loop, implementation, parts=parts)[0])
    radius = float(np.abs(eigenvalues).max())
    stable = radius < 1.0 - UNIT_CIRCLE_TOLERANCE
    checks = [Check("sampled_stable", stable,
                    f"sampled at {implementation.sample_time:g} s with a delay of "
                    f"{implementation.delay} samples: largest |z| = {radius:.6g}",
                    {"max_abs_eigenvalue": radius})]
    if not stable:
        checks.append(Check("delay_margin", False, "no delay margin: the sampled loop is "
                            "unstable at the case's delay"))
        checks.append(Check("sample_time_margin", False, "no sample-time margin: the sampled "
                            "loop is unstable at the case's sample time"))
        return SampledVerdict(eigenvalues, False, None, None, tuple(checks))
    delay = largest_stable_delay(  # one discretization serves every delay
        delay_test(loop, implementation, parts), implementation.delay, MAX_DELAY)

    def stable_at_period(t: float) -> bool:  # the rest blocks serve every period
        changed = replace(implementation, sample_time=t)
        return delay_test(loop, changed, period_parts(loop, changed, parts.blocks,
                                                      pieces=pieces, plant=plant))(
            implementation.delay)

    period = first_loss(stable_at_period, implementation.sample_time, MAX_PERIOD, SCAN_RATIO,
                        1e-4)
    checks.append(_margin_check("delay_margin", delay, implementation.delay, MAX_DELAY,
                                "samples", implementation.sample_time))
    checks.append(_margin_check("sample_time_margin", period, implementation.sample_time,
                                MAX_PERIOD, "s", None))
    return SampledVerdict(eigenvalues, True, delay, period, tuple(checks))


def _margin_check(name, largest, value, limit, unit, period) -> Check:
    if largest is None:
        return Check(name, True, f"stable up to the search limit {limit:g} {unit}",
                     {"largest": None, "value": value, **capped_margin(limit)})
    seconds = f" ({largest * period:.4g} s)" if period else ""
    ok = largest > value
    return Check(name, ok, f"largest stable {largest:g} {unit}{seconds} against the case's "
                           f"{value:g} {unit} (margin {largest - value:g} {unit})",
                 {"largest": largest, "value": value, "margin": largest - value})


LIMIT_START = 0.2  # the sample-time limit's scan starts at 0.2 / |lambda|max (stable there)
DEFAULTS_ASSUMED = ("[implementation]'s defaults: set-points held (ZOH), no F_b filter, no "
                    "delay, a continuous joint PD")


def sample_time_limit(loop: CartesianLoop, plant=None) -> dict:
    """The largest sample time at which the design, implemented with ``[implementation]``'s
    defaults, stays stable: sample_time_margin's scan (the first loss of stability, steps of
    SCAN_RATIO, then bisection to 1e-4), started at LIMIT_START over the fastest mode of the
    continuous loop (``plant``: a compliant base's linearization, as in sampled_verdict)."""
    a, _ = loop.linearize_at_rest()
    rates = [np.abs(np.linalg.eigvals(a))]
    if plant is not None:
        rates.append(np.abs(np.linalg.eigvals(plant.a)))
    if np.linalg.eigvals(a).real.max() >= 0:
        return {"seconds": None, "assumes": DEFAULTS_ASSUMED,
                "reason": "the continuous loop is not stable"}
    start = min(LIMIT_START / max(float(np.concatenate(rates).max()), 1e-12), MAX_PERIOD / 2)
    blocks = loop.rest_blocks()

    def stable_at(period: float) -> bool:
        implementation = Implementation(sample_time=period)
        return is_stable(loop, implementation,
                         period_parts(loop, implementation, blocks, plant=plant))

    while not stable_at(start) and start > 1e-9:  # a design faster than its own modes say
        start /= 4.0
    seconds = first_loss(stable_at, start, MAX_PERIOD, SCAN_RATIO, 1e-4)
    return {"seconds": seconds, "assumes": DEFAULTS_ASSUMED, "searched_from": start,
            "searched_to": MAX_PERIOD,
            "reason": None if seconds is not None else
            f"stable at every sample time up to the search limit {MAX_PERIOD:g} s"}
