"""A run judged against the requirements that apply to a trajectory: it did not diverge, it
follows the desired impedance (19) (``response_fidelity``, ``max_response_error``) and it
settles as fast as the requirement on its decay asks (``decay_rate``, ``min_decay_ratio``).

Both are measured on the nonlinear run itself, against the desired impedance's response to
the same load step (``SimulationResult.desired_pose``, exact at the samples):

- response_fidelity: max over t >= step_time of |x_i(t) - x_des,i(t)| / |x_des,i(inf)| on
  the loaded axes i (those whose desired static offset K_d^-1 F exceeds 1 % of the largest);
- decay_rate: the desired response settles to SETTLE (2 %) of its static offset at t_d after
  the step; an exponential decaying min_decay_ratio times as fast gets there at
  t_d / min_decay_ratio. The run passes when its error |x_i(t) - x_i,static| / |x_des,i(inf)|
  stays below SETTLE on every loaded axis from then on (x_i,static: the run's own last
  sample, so an offset in the static stiffness is not counted twice, response_fidelity sees
  it). Where t_d / min_decay_ratio lies beyond the run, the check is not evaluated and the
  result says so (``not_evaluated``): a check that was not evaluated does not pass.
"""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.requirements import loaded_axes, requirements_of
from fts_analysis.analysis.verdict import sampling_warning

SETTLE = 0.02  # the settling band, relative to the desired static offset


def _static_offset(case) -> np.ndarray:
    """K_d^-1 F: the desired impedance's static offset under the case's load."""
    force = np.atleast_1d(np.asarray(case.load.force, dtype=float))
    return np.linalg.solve(np.atleast_2d(case.impedance.stiffness), force)


def divergence_check(run) -> Check:
    """``converged``: the run reached its end without diverging or being stopped."""
    return Check("converged", bool(run.success), run.message,
                 {"diverged_at": run.diverged_at})


def fidelity_check(run, case, limit: float) -> Check:
    """``response_fidelity`` of the run against the desired impedance (19)."""
    static = _static_offset(case)
    if not run.success:
        return Check("response_fidelity", False, "not meaningful: the run did not reach its "
                     "end", {"error": None, "limit": limit, "reason": "run stopped"})
    if not np.any(static):
        return Check("response_fidelity", False, "not meaningful: the case has no load, so "
                     "there is no desired response to follow",
                     {"error": None, "limit": limit, "reason": "no load"})
    after = run.t >= case.load.step_time
    worst = (-1.0, 0, 0.0)
    per_axis = {}
    for i in loaded_axes(static):
        gap = np.abs(run.pose[after, i] - run.desired_pose[after, i]) / abs(static[i])
        k = int(np.argmax(gap))
        per_axis[run.axes[i]] = float(gap[k])
        if gap[k] > worst[0]:
            worst = (float(gap[k]), int(i), float(run.t[after][k]))
    error, axis, at = worst
    peak = float(np.abs(run.pose[after, axis] - run.x0[axis]).max())
    return Check("response_fidelity", bool(error <= limit),
                 f"simulated response against the desired impedance (19): largest |x - x_des| "
                 f"/ |x_des(inf)| = {error:.3g} on {run.axes[axis]} at t = {at:.4g} s (peak "
                 f"|x - x_0| {peak:.4g}, desired static {abs(static[axis]):.4g}; limit "
                 f"{limit:g})",
                 {"error": error, "limit": limit, "axis": run.axes[axis], "at_time": at,
                  "per_axis": per_axis, "peak_offset": peak,
                  "desired_static": float(abs(static[axis]))})


def _settled_from(t: np.ndarray, error: np.ndarray) -> float | None:
    """The first time from which ``error`` stays below SETTLE (None: never)."""
    outside = np.flatnonzero(error > SETTLE)
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == t.size - 1:
        return None
    return float(t[outside[-1] + 1])


def decay_check(run, case, ratio: float) -> Check | str:
    """``decay_rate`` of the run (see the module docstring), or why it is not evaluated."""
    static = _static_offset(case)
    if not run.success or not np.any(static):
        return "the run did not reach its end" if not run.success else "the case has no load"
    after = run.t >= case.load.step_time
    t = run.t[after] - case.load.step_time
    axes = loaded_axes(static)
    desired = np.max([np.abs(run.desired_pose[after, i] - run.x0[i] - static[i]) /
                      abs(static[i]) for i in axes], axis=0)
    settles = _settled_from(t, desired)
    if settles is None:
        return ("the desired impedance itself does not settle to "
                f"{SETTLE:g} of its static offset within the run")
    allowed = settles / ratio
    if allowed > t[-1]:
        return (f"the run ends {t[-1]:.4g} s after the step, before the {allowed:.4g} s by "
                f"which the requirement (min_decay_ratio {ratio:g}) asks it to settle")
    final = run.pose[-1]
    error = np.max([np.abs(run.pose[after, i] - final[i]) / abs(static[i]) for i in axes],
                   axis=0)
    achieved = _settled_from(t, error)
    ok = achieved is not None and achieved <= allowed
    when = "never settles" if achieved is None else f"settles at {achieved:.4g} s"
    return Check("decay_rate", bool(ok),
                 f"the run {when} after the step (within {SETTLE:g} of its final value); the "
                 f"desired impedance at {settles:.4g} s; allowed {allowed:.4g} s (limit "
                 f">= {ratio:g} of the desired decay)",
                 {"settling_time": achieved, "desired_settling_time": settles,
                  "allowed": allowed, "limit": ratio,
                  "ratio": None if not achieved else settles / achieved})


def judge(run, case):
    """(checks, warnings, not_evaluated): the run against the case's requirements."""
    req = requirements_of(case.document)
    checks = [divergence_check(run), fidelity_check(run, case, req.max_response_error)]
    not_evaluated = {}
    decay = decay_check(run, case, req.min_decay_ratio)
    if isinstance(decay, Check):
        checks.append(decay)
    else:
        not_evaluated["decay_rate"] = decay
    warnings = [] if case.implementation is not None else [sampling_warning(None)]
    return tuple(checks), tuple(warnings), not_evaluated
