"""What PASS means for a design: the ``[requirements]`` of a case, each a named check.

Stability alone says that some eigenvalues lie in the left half-plane; these checks say
whether the loop does what the desired impedance (19) asks of it:

- ``response_fidelity``: max over t of |x_i(t) - x_des,i(t)| / |x_des,i(inf)| on the loaded
  axes i, the step response of the linear model under the case's load against the desired
  impedance under the same load (the exact discrete model at the samples when the controller
  is sampled); limit ``max_response_error``;
- ``decay_rate``: the slowest closed-loop mode decays at least ``min_decay_ratio`` times as
  fast as the slowest mode of the desired impedance (sampled: ln|z| / T);
- optional: ``stiffness_error`` (``max_stiffness_error``), ``drift`` (``max_drift``),
  ``sample_time_margin_requirement`` and ``delay_margin_requirement``
  (``min_sample_time_margin`` relative, ``min_delay_margin`` in samples).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.checks import Check, capped_margin, not_applicable
from fts_analysis.analysis.judging import DEFAULTS
from fts_analysis.analysis.response import (
    LinearModel,
    desired_model,
    sampled_frequency_response,
    step_responses,
)
from fts_analysis.analysis.result import complex_pairs
from fts_analysis.analysis.sampled import MAX_DELAY, MAX_PERIOD
from fts_analysis.errors import CaseError

LOADED_AXIS = 1e-2  # an axis is loaded when its desired static offset exceeds this share
FIXED_POINT = 1e-9  # a load whose desired offset is below this share of K_d^-1 F moves nothing


@dataclass(frozen=True)
class Requirements:
    """The limits of a case's ``[requirements]`` (None: that requirement is off)."""

    max_response_error: float = DEFAULTS["max_response_error"]
    min_decay_ratio: float = DEFAULTS["min_decay_ratio"]
    max_stiffness_error: float | None = None
    max_drift: float | None = None
    min_sample_time_margin: float | None = None
    min_delay_margin: int | None = None
    thin_margin: float = 0.2
    min_contact_stiffness: float = 1000.0
    contacts: str = "warn"
    strict: bool = False


def requirements_of(doc: dict) -> Requirements:
    """The requirements of a validated case document (defaults where the case sets none)."""
    section = doc.get("requirements") or {}
    known = Requirements.__dataclass_fields__  # other keys (min_environment_stiffness) are
    return Requirements(**{k: v for k, v in section.items() if k in known})  # read elsewhere


def desired_decay(model: LinearModel) -> float:
    """Slowest decay rate [1/s] of the desired impedance's modes."""
    return float(desired_model(model.impedance).decay_rates().min())


def decay_check(model: LinearModel, ratio_limit: float) -> Check:
    """``decay_rate``: slowest closed-loop decay over the desired impedance's slowest."""
    closed, desired = float(model.decay_rates().min()), desired_decay(model)
    ratio = closed / desired
    where = "ln|z|/T of the sampled loop" if model.period else "-Re(lambda)"
    return Check("decay_rate", bool(ratio >= ratio_limit),
                 f"slowest closed-loop mode decays at {closed:.4g} 1/s ({where}), the desired "
                 f"impedance's slowest at {desired:.4g} 1/s: ratio {ratio:.3g} (limit "
                 f">= {ratio_limit:g})",
                 {"closed_loop_rate": closed, "desired_rate": desired, "ratio": ratio,
                  "limit": ratio_limit})


def load_directions(force: np.ndarray, m: int) -> list[np.ndarray]:
    """The case's load, or a unit load on each axis when the case has none."""
    force = np.atleast_1d(np.asarray(force, dtype=float))
    return [force] if np.any(force) else list(np.eye(m))


def loaded_axes(static: np.ndarray) -> np.ndarray:
    """Indices of the axes whose desired static offset counts (LOADED_AXIS of the largest)."""
    size = np.abs(static)
    return np.flatnonzero(size > LOADED_AXIS * size.max())


@dataclass(frozen=True)
class Fidelity:
    """The response error of one load: per axis, and where it peaks."""

    error: float
    axis: int
    at_time: float
    per_axis: dict


def fidelity_of(model: LinearModel, force: np.ndarray, horizon: float):
    """(Fidelity, StepResponse): largest |x_i - x_des,i| / |x_des,i(inf)| over the loaded
    axes i, for one load."""
    response = step_responses(model, force, horizon)
    static = response.desired_static
    per_axis, worst = {}, (-1.0, 0, 0.0)
    for i in loaded_axes(static):
        gap = np.abs(response.achieved[:, i] - response.desired[:, i]) / abs(static[i])
        k = int(np.argmax(gap))
        per_axis[model.axes[i]] = float(gap[k])
        if gap[k] > worst[0]:
            worst = (float(gap[k]), int(i), float(response.t[k]))
    return Fidelity(worst[0], worst[1], worst[2], per_axis), response


def moves_loaded_point(model: LinearModel, force: np.ndarray) -> bool:
    """Whether the desired impedance (19) moves the loaded point under ``force``: its static
    offset K_d^-1 F_task (F_task = desired_input F, zero for a point on the base) is more than
    FIXED_POINT of K_d^-1 F, the offset of the same load at the tip."""
    stiffness = np.atleast_2d(model.impedance.stiffness)
    static = np.linalg.solve(stiffness, model.desired_input @ force)
    scale = np.abs(np.linalg.solve(stiffness, force)).max()
    return bool(np.abs(static).max() > FIXED_POINT * scale)


def fidelity_check(model: LinearModel, force: np.ndarray, limit: float, horizon: float):
    """(``response_fidelity`` check, the worst StepResponse or None): the step response of
    the linear model against the desired impedance (19)."""
    if not model.stable:
        return Check("response_fidelity", False, f"not meaningful: the {model.label} is not "
                     "stable, so its step response does not settle",
                     {"error": None, "limit": limit, "reason": "unstable loop"}), None
    given = load_directions(force, model.m)
    moving = [j for j, f in enumerate(given) if moves_loaded_point(model, f)]
    loads = [given[j] for j in moving]
    if not loads:
        which = "under the case's load" if np.any(force) else "under any load"
        return not_applicable(
            "response_fidelity", f"the loaded point does not move {which} (a point fixed to "
            "the base above the sensor: the sensor feels the load, but the desired impedance "
            "(19) gives the point no motion to compare)",
            {"error": None, "limit": limit, "reason": "the loaded point does not move"}), None
    results = [fidelity_of(model, f, horizon) for f in loads]
    worst = max(range(len(results)), key=lambda j: results[j][0].error)
    fid, response = results[worst]
    which = ("under the case's load" if len(given) == 1 else
             f"under a unit load on {model.axes[moving[worst]]} (the case has no load)")
    return Check("response_fidelity", bool(fid.error <= limit),
                 f"step response of the {model.label} {which}: largest |x - x_des| / "
                 f"|x_des(inf)| = {fid.error:.3g} on {model.axes[fid.axis]} at "
                 f"t = {fid.at_time:.4g} s (limit {limit:g})",
                 {"error": fid.error, "limit": limit, "axis": model.axes[fid.axis],
                  "at_time": fid.at_time, "per_axis": fid.per_axis}), response


def stiffness_error_check(effective, desired, limit: float) -> Check:
    """``stiffness_error``: max_i |K_eff,ii - K_d,ii| / K_d,ii."""
    if effective is None:
        return Check("stiffness_error", False, "not meaningful: the loop has no effective "
                     "stiffness (not stable or not defined)",
                     {"error": None, "limit": limit, "reason": "no effective stiffness"})
    k_eff, k_d = np.diag(np.atleast_2d(effective)), np.diag(np.atleast_2d(desired))
    errors = np.abs(k_eff - k_d) / np.abs(k_d)
    worst = float(errors.max())
    return Check("stiffness_error", bool(worst <= limit),
                 f"effective vs desired stiffness: largest relative error {worst:.3g} "
                 f"(axis {int(np.argmax(errors))}; limit {limit:g})",
                 {"error": worst, "per_axis": errors.tolist(), "limit": limit})


def drift_check(model_error: dict | None, limit: float) -> Check:
    """``drift``: the steady-state drift of a [plant] unlike the model, per axis [m, rad]."""
    drift = np.zeros(1) if model_error is None else np.abs(model_error["drift"])
    worst = float(drift.max())
    where = "no [plant] section: no drift" if model_error is None else (
        f"steady-state drift of the plant: largest |x - x_0| = {worst:.4g}")
    return Check("drift", bool(worst <= limit), f"{where} (limit {limit:g} m or rad)",
                 {"drift": worst, "limit": limit})


def margin_requirement(name: str, sampled: dict | None, limit: float, relative: bool) -> Check:
    """A sample-time (relative) or delay (samples) margin against a required minimum."""
    if sampled is None:
        raise CaseError(f"case key 'requirements.{name}' needs an [implementation] section "
                        "(it is a margin of the sampled controller)")
    largest = sampled["largest_sample_time" if relative else "largest_delay"]
    own = sampled["sample_time" if relative else "delay"]
    check = f"{'sample_time' if relative else 'delay'}_margin_requirement"
    if sampled["max_abs_eigenvalue"] >= 1.0:
        return Check(check, False, "no margin: the sampled loop is unstable",
                     {"margin": None, "limit": limit})
    if largest is None:  # the search stopped at its cap: the margin is at least the cap's
        cap = MAX_PERIOD / own - 1.0 if relative else MAX_DELAY - own
        unit = "of the sample time" if relative else "samples"
        searched = (f"the sample-time search stops at {MAX_PERIOD:g} s" if relative else
                    f"the delay search stops at {MAX_DELAY} samples")
        ok = cap >= limit
        verdict = ("" if ok else "; the requirement lies beyond what was searched, so it "
                   "cannot be certified")
        return Check(check, bool(ok), f"margin at least {cap:.4g} {unit} ({searched}; limit "
                     f"{limit:g}){verdict}", {"margin": None, "limit": limit,
                                               **capped_margin(cap)})
    margin = largest / own - 1.0 if relative else largest - own
    unit = "of the sample time" if relative else "samples"
    return Check(check, bool(margin >= limit),
                 f"margin {margin:.4g} {unit} (largest stable {largest:g}; limit {limit:g})",
                 {"margin": margin, "limit": limit})


def requirement_checks(model: LinearModel, case, effective, extra: dict):
    """(every requirement of the case as checks, in a fixed order; the step response behind
    ``response_fidelity`` or None). The response runs over the case's duration, and at
    least 10 time constants of the desired impedance's slowest mode."""
    req = requirements_of(case.document)
    horizon = max(case.load.duration, 10.0 / desired_decay(model))
    fidelity, response = fidelity_check(model, case.load.force, req.max_response_error,
                                        horizon)
    checks = [fidelity, decay_check(model, req.min_decay_ratio)]
    if req.max_stiffness_error is not None:
        checks.append(stiffness_error_check(effective, case.impedance.stiffness,
                                            req.max_stiffness_error))
    if req.max_drift is not None:
        checks.append(drift_check(extra.get("model_error"), req.max_drift))
    if req.min_sample_time_margin is not None:
        checks.append(margin_requirement("min_sample_time_margin", extra.get("sampled"),
                                         req.min_sample_time_margin, True))
    if req.min_delay_margin is not None:
        checks.append(margin_requirement("min_delay_margin", extra.get("sampled"),
                                         req.min_delay_margin, False))
    return tuple(checks), response


def requirements_json(case) -> dict:
    """The limits in force, for the JSON (None: off)."""
    req = requirements_of(case.document)
    return {k: getattr(req, k) for k in Requirements.__dataclass_fields__}


def not_meaningful_reason(model: LinearModel) -> str | None:
    """Why the equilibrium and the effective stiffness mean nothing: the loop as it runs is
    not stable (None where it is)."""
    if model.stable:
        return None
    values = model.eigenvalues
    worst = (f"largest |z| {np.abs(values).max():.6g}" if model.period else
             f"largest real part {values.real.max():.6g} 1/s")
    return (f"the {model.label} is not stable ({worst}): it settles at no equilibrium, so "
            "the equilibrium, the effective stiffness and the achieved response are not "
            "meaningful")


def sampled_views(model: LinearModel, extra: dict):
    """(discrete eigenvalues, sampled frequency response or None) of a sampled model, also
    written into ``extra["sampled"]`` for the JSON; (None, None) for a continuous model."""
    if model.period is None:
        return None, None

    values = model.eigenvalues
    response = sampled_frequency_response(model) if model.stable else None
    extra["sampled"] = {**extra.get("sampled", {}), "eigenvalues": complex_pairs(values),
                        "frequency_response": None if response is None else
                        response.to_json_dict(),
                        "frequency_response_reason": None if model.stable else
                        "the sampled loop is not stable"}
    return values, response
