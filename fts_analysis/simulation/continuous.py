"""Nonlinear time-domain simulation of a closed loop under a step of the case's load.

The full loop runs (plant, joint PD, measured base wrench, admittance), integrated by LSODA
with the closed-form linearization at rest as its Jacobian, under a load interpolated toward
the Jacobian at the predicted loaded equilibrium (loops/load_jacobian.py): the loop is stiff
(its inner PD poles are two decades faster than the admittance), and along the load's path
that matrix is an excellent Newton matrix. A failed or diverging run is data on the result, not an
exception.

Each window is first integrated by ``scipy.integrate.odeint`` (ODEPACK's LSODA, called once
for all the window's samples: about 1 ms of driver cost for the 3 s paper-L run, against about
11 ms for ``solve_ivp``'s Python stepping and event loop). Where anything is unusual (a guard
of the right-hand side fires, a state leaves the divergence bound or is not finite, the
fast run's evaluation budget is spent, odeint reports a failure) the window is handed to
``solve_ivp`` (LSODA, the divergence event), which decides it exactly as before, from the
window's start with the guards' counters as they were.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from fts_analysis.case.limits import MAX_SIMULATION_SECONDS
from fts_analysis.errors import FtsError
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.load_jacobian import load_path_jacobian
from fts_analysis.numerics.flow import linear_flow, second_order_matrix

# What stops a run as data on the result, not as an exception: the loop's own refusals (the
# set-point left the workspace, (27) found no root) and a matrix of the loop that is exactly
# singular where the state has gone (the admittance's inertia J_b^T Lambda_d - M_c J^-1, J, J_e)
LOOP_FAILURES = (FtsError, np.linalg.LinAlgError)


def failure_reason(err: Exception) -> str:
    """Why the loop could not be evaluated, in the words a run's message quotes."""
    if isinstance(err, np.linalg.LinAlgError):
        return (f"a matrix of the closed loop is singular at this state ({err}: the arm at a "
                "singularity of its task, its set-point map or the admittance)")
    return str(err)

DEFAULT_RTOL = 1e-7  # with DEFAULT_ATOL, positions are accurate to about 3e-9 on paper-L
DEFAULT_ATOL = 1e-10
DIVERGENCE_NORM = 1e3  # |z - z_rest| beyond this [rad, m, rad/s, m/s] counts as diverged
MAX_RHS = 2_000_000  # hard cap on right-hand-side evaluations: every run ends in bounded time
FAST_RHS_BUDGET = 200_000  # evaluations the odeint pass may spend on one window before
                           # handing it to solve_ivp (a run that needs more is unusual)


@dataclass(frozen=True)
class LoadStep:
    """A constant wrench ``force`` (m,) switched on at ``step_time`` and held to ``duration``."""

    force: np.ndarray
    step_time: float
    duration: float


@dataclass(frozen=True)
class SimulationResult:
    """Sampled response of a run; every array has one row per sample time.

    t (N,) [s]; states (N, 2n+2m); pose, setpoint, base_wrench, desired_pose (N, m), absolute;
    x0 (m,); axes names the m task coordinates. ``diverged_at`` is the time divergence was
    detected (None otherwise); ``n_rhs`` counts right-hand-side evaluations and
    ``compute_seconds`` the integration alone.
    """

    t: np.ndarray
    states: np.ndarray
    pose: np.ndarray
    setpoint: np.ndarray
    base_wrench: np.ndarray
    desired_pose: np.ndarray
    x0: np.ndarray
    axes: tuple[str, ...]
    success: bool
    message: str
    diverged_at: float | None
    n_rhs: int
    compute_seconds: float
    contact: dict | None = None  # impact and settling at an [environment] (loops/composed.py)
    # the run judged (simulation/judge.py): its checks, warnings and the checks not evaluated
    checks: tuple = ()
    warnings: tuple = ()
    not_evaluated: dict | None = None
    # F_b (m,) at the pre-step equilibrium: the loop at rest, no load (simulation/run.py)
    rest_base_wrench: np.ndarray | None = None

    @property
    def verdict(self) -> str:
        """``fail`` when a check failed (or none ran and it diverged), else ``warn`` where a
        warning holds, else ``pass``."""
        if not self.success or not all(c.passed for c in self.checks):
            return "fail"
        return "warn" if self.warnings else "pass"

    @property
    def final_offset(self) -> np.ndarray:
        return self.pose[-1] - self.x0

    @property
    def max_offset(self) -> np.ndarray:
        """Largest |x - x_0| per axis over the run."""
        return np.abs(self.pose - self.x0).max(axis=0)

    @property
    def desired_final_offset(self) -> np.ndarray:
        return self.desired_pose[-1] - self.x0

    def to_json_dict(self) -> dict:
        return {
            "axes": list(self.axes),
            "final_offset": self.final_offset.tolist(),
            "max_offset": self.max_offset.tolist(),
            "desired_final_offset": self.desired_final_offset.tolist(),
            "success": bool(self.success),
            "message": self.message,
            "diverged_at": self.diverged_at,
            "n_rhs": int(self.n_rhs),
            "compute_seconds": float(self.compute_seconds),
            "samples": int(self.t.size),
            **({"rest_base_wrench": self.rest_base_wrench.tolist()}
               if self.rest_base_wrench is not None else {}),
            **({"contact": self.contact} if self.contact is not None else {}),
            "verdict": self.verdict,
            "checks": [c.to_json_dict() for c in self.checks],
            "warnings": [w.to_json_dict() for w in self.warnings],
            "not_evaluated": self.not_evaluated or {},
        }


class _CountedRhs:
    """The loop's rhs with an evaluation counter and guards.

    Where the loop cannot be evaluated (the set-point left the workspace, the evaluation cap
    was reached) it records why and returns NaN, which stops the integrator with its samples
    so far intact.
    """

    def __init__(self, loop: CartesianLoop, seconds: float | None = None, progress=None,
                 duration: float = 0.0):
        self.loop, self.count, self.failure = loop, 0, None
        self.seconds = MAX_SIMULATION_SECONDS if seconds is None else seconds
        self.deadline = time.perf_counter() + self.seconds
        self.progress, self.duration = progress, duration

    def tick(self, t: float) -> bool:
        """Every 64 evaluations: report ``t`` to ``progress``; True past the deadline."""
        if self.progress is not None:
            self.progress(float(t), self.duration)
        return time.perf_counter() > self.deadline

    def __call__(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        self.count += 1
        if self.count > MAX_RHS:
            return self._fail(t, z, f"stopped: no result within {MAX_RHS} right-hand-side "
                                    "evaluations (the integration makes no progress)")
        if self.count % 64 == 0 and self.tick(t):
            return self._fail(t, z, f"stopped: no result within {self.seconds:g} s of wall "
                                    "clock (--max-seconds; the integration makes no progress: "
                                    "a stiff contact or a fast mode it must resolve)")
        if not np.all(np.isfinite(z)):
            return self._fail(t, z, "the state is no longer finite")
        try:
            return self.loop.rhs(t, z, f_ext)
        except LOOP_FAILURES as err:
            return self._fail(t, z, failure_reason(err))

    def _fail(self, t: float, z: np.ndarray, why: str) -> np.ndarray:
        if self.failure is None:
            self.failure = (float(t), why)
        return np.full_like(z, np.nan)


class _HandOver(Exception):
    """The odeint pass leaves its window to solve_ivp."""


def _fast_window(rhs: _CountedRhs, z: np.ndarray, t0: float, ends: np.ndarray,
                 f: np.ndarray, rtol: float, atol: float, jac,
                 rest: np.ndarray) -> np.ndarray | None:
    """States (len(ends), N) at the times ``ends`` of one window (its samples and its end), by
    one odeint call; None: solve_ivp decides.

    Every state the integrator asks about must be finite and inside the divergence bound
    (in the 2-norm, which bounds the max-norm of the event), the loop must evaluate without
    an FtsError and the evaluations must stay within FAST_RHS_BUDGET, MAX_RHS and the
    wall-clock deadline; otherwise the pass stops and returns None, with the counter of
    ``rhs`` back at its value on entry.
    """
    # here, not at the top: scipy.integrate (0.3 s, pulls in scipy.optimize): only simulations
    from scipy.integrate import odeint

    if ends.size == 0:
        return None
    loop, start, limit = rhs.loop, rhs.count, min(MAX_RHS, rhs.count + FAST_RHS_BUDGET)

    def evaluate(t, y):
        rhs.count += 1
        if rhs.count > limit or (rhs.count % 64 == 0 and rhs.tick(t)):
            raise _HandOver
        deviation = y - rest  # |.|_2 >= max |.|: inside the 2-norm bound is inside the bound
        if not deviation.dot(deviation) < DIVERGENCE_NORM ** 2:  # (NaN fails too)
            raise _HandOver
        try:
            return loop.rhs(t, y, f)
        except LOOP_FAILURES:
            raise _HandOver from None

    times = np.concatenate([[t0], ends])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            states, info = odeint(evaluate, z, times, args=(), Dfun=jac,
                                  rtol=rtol, atol=atol, tfirst=True, full_output=True,
                                  mxstep=FAST_RHS_BUDGET)
    except _HandOver:
        states, info = None, None
    if info is None or info["message"] != "Integration successful." or not np.all(
            np.isfinite(states)):
        rhs.count = start
        return None
    return states[1:]


def desired_response(impedance, force: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Offsets x - x_0 (N, m) of the desired impedance (19) under a step of ``force`` at t = 0.

    ``times`` (N,) [s]; before the step (t <= 0) the offset is zero. The deviation from the
    loaded equilibrium flows as exp(A t); see :func:`linear_flow`.
    """
    m = force.size
    a = second_order_matrix(impedance.inertia, impedance.damping, impedance.stiffness)
    static = np.linalg.solve(impedance.stiffness, force)
    start = np.concatenate([-static, np.zeros(m)])  # deviation from the loaded equilibrium
    return static + linear_flow(a, start, np.maximum(times, 0.0))[:, :m]


def _sample_outputs(loop, states: np.ndarray, forces: np.ndarray):
    """(pose, x_d, F_b) (N, m) of the samples: the loop's fused evaluation where it has one
    (fast/planar3.py), else the loop's own methods per sample."""
    fused = getattr(loop, "twin", None)  # a composed loop (environment, sensor) has none
    if fused is not None:
        return fused.sample_outputs(states, forces)
    poses = np.array([loop.pose(z) for z in states])
    setpoints = np.array([loop.setpoint(z) for z in states])
    wrenches = np.array([loop.measured_wrench(z, f) for z, f in zip(states, forces)])
    return poses, setpoints, wrenches


def _windows(times: np.ndarray, step_time: float):
    """Integration windows (t0, t1, loaded), split at the load step."""
    step = min(step_time, times[-1])
    return [(0.0, step, False), (step, times[-1], True)]


def _leaves_bounds(rest: np.ndarray):
    def event(t, z, f_ext):
        return DIVERGENCE_NORM - np.max(np.abs(z - rest))

    event.terminal = True
    return event


def simulate(loop: CartesianLoop, load: LoadStep, axes: tuple[str, ...],
             rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
             sample_time: float = 1e-3, seconds: float | None = None,
             progress=None) -> SimulationResult:
    """Run the nonlinear loop from rest under ``load``; sample every ``sample_time`` seconds.

    The run stops, reported on the result, after MAX_RHS right-hand sides or ``seconds`` of
    wall clock (default MAX_SIMULATION_SECONDS). ``progress(t, duration)``, where given, hears
    the simulated time every 64 right-hand sides.
    """
    # here, not at the top: scipy.integrate (0.3 s, pulls in scipy.optimize): only simulations
    from scipy.integrate import solve_ivp

    rest = loop.rest_state()
    a_rest, b_rest = loop.linearize_at_rest()
    rhs = _CountedRhs(loop, seconds, progress, load.duration)
    count = int(round(load.duration / sample_time))
    times = np.linspace(0.0, count * sample_time, count + 1)
    force = np.asarray(load.force, dtype=float)
    event = _leaves_bounds(rest)
    stamps, states, diverged_at, message = [0.0], [rest], None, "finished"
    z, started = rest, time.perf_counter()
    for t0, t1, loaded in _windows(times, load.step_time):
        if t1 <= t0:
            continue
        f = force if loaded else np.zeros_like(force)
        inside = times[(times > t0) & (times <= t1)]
        # the window ends at t1 itself, a sample or not (a load step between two samples)
        ends = inside if inside.size and inside[-1] == t1 else np.append(inside, t1)
        jac, spent = load_path_jacobian(loop, a_rest, b_rest, f)  # the Newton matrix
        rhs.count += spent
        fast = _fast_window(rhs, z, t0, ends, f, rtol, atol, jac, rest)
        if fast is not None:
            stamps.extend(inside)
            states.extend(fast[:inside.size])
            z = fast[-1]
            continue
        sol = solve_ivp(rhs, (t0, t1), z, method="LSODA", t_eval=ends, args=(f,),
                        rtol=rtol, atol=atol, jac=jac, events=event)
        # with t_eval and no sample reached, SciPy returns t and y as empty lists
        sol_t = np.asarray(sol.t, dtype=float)
        sol_y = np.asarray(sol.y, dtype=float).reshape(z.size, sol_t.size)
        good = np.all(np.isfinite(sol_y), axis=0) & (np.arange(sol_t.size) < inside.size)
        stamps.extend(sol_t[good])
        states.extend(sol_y.T[good])
        if sol.status != 0 or rhs.failure is not None:  # NaN from a guard may pass LSODA
            if sol.status == 1:
                diverged_at, why = float(sol.t_events[0][0]), "the state left every bound"
            elif rhs.failure is not None:
                diverged_at, why = rhs.failure
            else:
                diverged_at, why = float(stamps[-1]), sol.message
            verb = "stopped" if why.startswith("stopped") else "diverged"
            message = f"{verb} at t = {diverged_at:.6g} s: {why.removeprefix('stopped: ')}"
            break
        z = sol_y[:, -1]
    elapsed = time.perf_counter() - started
    t_out, z_out = np.array(stamps), np.array(states)
    forces = np.where((t_out >= load.step_time)[:, None], force[None, :], 0.0)
    if diverged_at is None:
        pose, setpoint, wrench = _sample_outputs(loop, z_out, forces)
    else:  # a diverged run reports what its states say; no model calls far outside bounds
        pose = np.array([loop.pose(s) for s in z_out])
        setpoint = np.array([loop.setpoint(s) for s in z_out])
        wrench = np.full_like(pose, np.nan)
    desired = loop.x0 + desired_response(loop.impedance, force, t_out - load.step_time)
    desired[t_out < load.step_time] = loop.x0
    return SimulationResult(t_out, z_out, pose, setpoint, wrench, desired, loop.x0, axes,
                            diverged_at is None, message, diverged_at, rhs.count, elapsed)
