"""simulate a case: the loop composed of its parts under the case's [load], continuous or
sampled, on one BLAS thread (errors.finite_numerics reports a numerical breakdown)."""

from __future__ import annotations

import dataclasses

import numpy as np

from fts_analysis.case.document import simulation_samples
from fts_analysis.case.sections import Case
from fts_analysis.errors import CaseError, finite_numerics
from fts_analysis.loops.build import closed_loop
from fts_analysis.loops.composed import compose, contact_summary
from fts_analysis.loops.one_dof import is_defined
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.simulation import continuous
from fts_analysis.simulation.continuous import SimulationResult
from fts_analysis.simulation.judge import judge
from fts_analysis.simulation.sampled import simulate_sampled


@single_threaded
def simulate(case: Case, rtol: float | None = None, atol: float | None = None,
             max_seconds: float | None = None, progress=None) -> SimulationResult:
    """Nonlinear step response of a case under its ``[load]``, judged against the case's
    requirements that apply to a trajectory (simulation/judge.py); a SimulationResult.

    The loop is composed of its parts (loops/composed.py): the robot, the base (rigid or
    [sensor]), the environment ([environment]) and the controller, continuous (integrated by
    LSODA) or sampled ([implementation]: AdmittanceController on the continuous plant).
    The run stops, reported on the result, after ``max_seconds`` of wall clock (default
    case.limits.MAX_SIMULATION_SECONDS); ``progress(t, duration)`` hears how far it got.
    """
    simulation_samples(case)  # ResourceError before any work where the run would not fit
    return finite_numerics(lambda: _simulate(case, rtol, atol, max_seconds, progress))


def _simulate(case: Case, rtol: float | None, atol: float | None,
              max_seconds: float | None = None, progress=None) -> SimulationResult:
    loop = closed_loop(case)
    if case.kind == "one-dof" and not is_defined(case):
        raise CaseError("the 1-DOF loop is not defined (M_d = M, or K_d = P for (18)); "
                        "nothing to simulate")
    force = np.atleast_1d(np.asarray(case.load.force, dtype=float))
    load = continuous.LoadStep(force, case.load.step_time, case.load.duration)
    parts = compose(case, loop)
    if case.implementation is not None:
        result = simulate_sampled(loop, case.implementation, load, case.axes, parts.base,
                                  parts.force, max_seconds, progress)
    else:
        result = continuous.simulate(
            parts.continuous, load, case.axes,
            rtol=continuous.DEFAULT_RTOL if rtol is None else rtol,
            atol=continuous.DEFAULT_ATOL if atol is None else atol, seconds=max_seconds,
            progress=progress)
    contact = contact_summary(parts, result, force)
    checks, warnings, not_evaluated = judge(result, case)
    return dataclasses.replace(result, contact=contact, checks=checks, warnings=warnings,
                               not_evaluated=not_evaluated,
                               rest_base_wrench=rest_base_wrench(parts.continuous))


def rest_base_wrench(loop) -> np.ndarray:
    """F_b (m,) at the pre-step equilibrium: the loop's rest state under no load (the sampled
    controller holds the same rest, so one reading serves both)."""
    return np.atleast_1d(np.asarray(loop.measured_wrench(loop.rest_state(), np.zeros(loop.m)),
                                    dtype=float))
