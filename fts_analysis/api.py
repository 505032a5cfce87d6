"""Entry points that dispatch on the case kind; the CLI and users' scripts call these."""

from __future__ import annotations

from fts_analysis.analysis.result import AnalysisResult
from fts_analysis.case.document import Case
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.numerics.threads import single_threaded


def finite_numerics(run):
    """``run()``, with a numerical breakdown (a singular or non-finite matrix) as a
    ConfigurationError (exit 2 in the CLI; a sweep point where nothing passes):
    the schema keeps every number within 1e-12 to 1e12, but their combinations can still
    overflow the loop's matrices."""
    import numpy as np

    from fts_analysis.errors import ConfigurationError, FtsError

    try:
        return run()
    except FtsError:
        raise
    except (np.linalg.LinAlgError, FloatingPointError, OverflowError, ZeroDivisionError,
            ValueError) as err:
        if isinstance(err, ValueError) and not _non_finite(str(err)):
            raise
        raise ConfigurationError(
            f"the case's closed loop cannot be computed: a matrix is singular or not finite "
            f"({type(err).__name__}: {err}); expected gains, masses and lengths of magnitudes "
            "that work together (see README, Limits)") from None


def _non_finite(message: str) -> bool:
    return "inf" in message.lower() or "nan" in message.lower()


@single_threaded
def analyze(case: Case, environment_margin: bool = True) -> AnalysisResult:
    """Full linear analysis of a case: eigenvalues, equilibrium, stiffness, checks, Bode data.

    ``environment_margin=False`` skips the environment stiffness margin where no check needs
    it (sweeps)."""
    return finite_numerics(lambda: _analyze(case, environment_margin))


def _analyze(case: Case, environment_margin: bool) -> AnalysisResult:
    if case.kind != "one-dof":
        from fts_analysis.analysis.cartesian import analyze_cartesian

        return analyze_cartesian(case, environment_margin)
    from fts_analysis.analysis.one_dof import analyze_one_dof

    return analyze_one_dof(case, environment_margin)


def closed_loop(case: Case) -> CartesianLoop:
    """The closed loop of a case (the 1-DOF case runs the same loop with n = m = 1)."""
    if case.kind != "one-dof":
        from fts_analysis.analysis.cartesian import cartesian_loop

        return cartesian_loop(case)
    from fts_analysis.loops.one_dof import one_dof_loop

    return one_dof_loop(case)


def task_axes(case: Case) -> tuple[str, ...]:
    """Names of the task coordinates of a case."""
    return case.axes


@single_threaded
def simulate(case: Case, rtol: float | None = None, atol: float | None = None):
    """Nonlinear step response of a case under its ``[load]``; returns a SimulationResult.

    The loop is composed of its parts (loops/composed.py): the robot, the base (rigid or
    [sensor]), the environment ([environment]) and the controller, continuous (integrated by
    LSODA) or sampled ([implementation]: AdmittanceController on the continuous plant).
    """
    from fts_analysis.case.document import simulation_samples

    simulation_samples(case)  # ResourceError before any work where the run would not fit
    return finite_numerics(lambda: _simulate(case, rtol, atol))


def _simulate(case: Case, rtol: float | None, atol: float | None):
    import dataclasses

    import numpy as np

    from fts_analysis.simulation import continuous as sim
    from fts_analysis.loops.composed import compose, contact_summary

    loop = closed_loop(case)
    if case.kind == "one-dof":
        from fts_analysis.loops.one_dof import is_defined
        from fts_analysis.errors import CaseError

        if not is_defined(case):
            raise CaseError("the 1-DOF loop is not defined (M_d = M, or K_d = P for (18)); "
                            "nothing to simulate")
    force = np.atleast_1d(np.asarray(case.load.force, dtype=float))
    load = sim.LoadStep(force, case.load.step_time, case.load.duration)
    parts = compose(case, loop)
    if case.implementation is not None:
        from fts_analysis.simulation.sampled import simulate_sampled

        result = simulate_sampled(loop, case.implementation, load, task_axes(case), parts.base,
                                  parts.force)
    else:
        result = sim.simulate(parts.continuous, load, task_axes(case),
                              rtol=sim.DEFAULT_RTOL if rtol is None else rtol,
                              atol=sim.DEFAULT_ATOL if atol is None else atol)
    contact = contact_summary(parts, result, force)
    return result if contact is None else dataclasses.replace(result, contact=contact)


@single_threaded
def contact_map(case: Case, points: int = 5):
    """The map of the arm's body (analysis/contacts.py); planar and URDF cases."""
    from fts_analysis.analysis.contacts import contact_map as build
    from fts_analysis.errors import CaseError

    if case.kind == "one-dof":
        raise CaseError("contacts: a 1-DOF case has one point only (the mass); use analyze")
    return build(case, closed_loop(case), points)
