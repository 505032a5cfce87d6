"""The checks of the controller as it runs on a robot, added to any kind's analysis:
[implementation] (sampled data), [plant] (model errors) and [sensor] (a compliant sensor)."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.compliance import compliant_plant, sensor_checks
from fts_analysis.analysis.environment import environment_report
from fts_analysis.analysis.linear import is_hurwitz
from fts_analysis.analysis.sampled import sample_time_limit, sampled_verdict
from fts_analysis.analysis.sensitivity import model_sensitivity
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.compliant import compliant_loop
from fts_analysis.loops.environment import environment_of


def hardware_checks(loop: CartesianLoop, case, checks: tuple,
                    report_margin: bool = True) -> tuple[tuple, dict]:
    """The checks plus the sampled-data ones ([implementation]), the model-error ones
    ([plant]), the compliant sensor's ([sensor]) and the environment's ([environment]), with
    their numbers for JSON and report. ``report_margin=False`` (sweeps) skips the environment
    stiffness margin where no check needs it."""
    checks, extra = tuple(checks), {}
    compliant = None
    if case.kind != "one-dof":
        compliant = compliant_loop(case, loop)
    # the sampled controller on the compliant base
    plant = compliant_plant(compliant) if compliant is not None else None
    if case.implementation is not None:
        sampled = sampled_verdict(loop, case.implementation, plant)
        checks += sampled.checks
        extra["sampled"] = sampled.to_json_dict(case.implementation)
        extra["sample_time_limit"] = {
            "seconds": sampled.largest_period, "assumes": "the case's [implementation] "
            "(its filter, delay and PD) at other sample times",
            "reason": None if sampled.largest_period is not None else
            "unstable at the case's sample time" if not sampled.stable else
            "stable at every sample time up to the search limit"}
    elif report_margin:
        extra["sample_time_limit"] = sample_time_limit(loop, plant)
    if loop.has_model_error:
        check, extra["model_error"] = model_error(loop)
        checks += (check,)
    if report_margin:
        stable = all(c.passed for c in checks if c.name == "stable")
        extra["model_sensitivity"] = model_sensitivity(loop, case, stable)
    if compliant is not None:
        sensor, extra["sensor"] = sensor_checks(compliant)
        checks += sensor
    if report_margin or case.document.get("environment") or (
            case.document.get("requirements") or {}).get("min_environment_stiffness"):
        contact, extra["environment"] = environment_report(loop, case,
                                                           environment_of(case))
        checks += contact
    return checks, extra


def model_error(loop: CartesianLoop) -> tuple[Check, dict]:
    """Steady-state drift and stability of the loop on a plant unlike the controller's model.

    The unloaded equilibrium moves (an unmodelled payload weighs on the sensor and the joints
    as a force the controller cannot tell from a contact); the loop is linearized there by
    central differences of the full nonlinear right-hand side.
    """
    zeros = np.zeros(loop.m)
    z_eq = loop.equilibrium(zeros)
    a, _ = loop.linearize(z_eq, zeros)
    eigenvalues = np.linalg.eigvals(a)
    stable = is_hurwitz(eigenvalues)
    drift = loop.pose(z_eq) - loop.x0
    setpoint = loop.split(z_eq)[2] - loop.x0
    worst = float(eigenvalues.real.max())
    detail = (f"plant unlike the model: {'stable' if stable else 'not stable'} (largest real part "
              f"{worst:.6g} 1/s); steady-state drift x - x_0 = "
              "[" + ", ".join(f"{v:.6g}" for v in drift) + "]")
    values = {"drift": drift.tolist(), "setpoint_drift": setpoint.tolist(),
              "max_real_eig": worst, "stable": stable}
    return Check("plant_stable", stable, detail, values), values
