"""The columns of a sweep table: the grid's axes, stability, every check the case's
``analyze`` reports (those of its [implementation], [plant], [sensor] and [environment] too,
and its [requirements]), the effective stiffness, sampled the largest |z|, and the verdict.

``verdict`` (VERDICT_CODES): 2 pass, 1 warn, 0 fail, as ``check`` gives it at the point. A
1-DOF grid without [implementation], [plant], [sensor], [environment] or [uncertainty] is
evaluated vectorised (analysis/one_dof_batch.py): the checks of Section III and the
requirements from the closed forms, as ``check`` computes them; only a sample-time, delay or
environment-stiffness requirement sends its points through ``analyze`` one by one."""

from __future__ import annotations

from fts_analysis.analysis.one_dof_batch import check_names as one_dof_checks
from fts_analysis.case.sections import task_axes_of
from fts_analysis.loops.sensor import CALIBRATION_KEYS

HARDWARE_CHECKS = {  # in the order analyze appends them
    "implementation": ("sampled_stable", "delay_margin", "sample_time_margin"),
    "plant": ("plant_stable",),
    "sensor": ("compliant_stable", "sensor_stiffness_margin"),
    "environment": ("coupled_stable", "environment_stiffness_margin"),
}


VERDICT_CODES = {"pass": 2.0, "warn": 1.0, "fail": 0.0}
# the requirements' checks, in the order analyze appends them, and the key that turns each on
REQUIREMENT_CHECKS = (("response_fidelity", None), ("decay_rate", None),
                      ("stiffness_error", "max_stiffness_error"), ("drift", "max_drift"),
                      ("sample_time_margin_requirement", "min_sample_time_margin"),
                      ("delay_margin_requirement", "min_delay_margin"),
                      ("environment_stiffness_margin", "min_environment_stiffness"))


ROBUST_CHECKS = ("robust_stable", "robust_drift", "robust_requirements")  # with [uncertainty]


# the optional requirements the 1-DOF closed forms evaluate (sweep/closed_form_rows.py)
VECTORISED_REQUIREMENTS = ("max_stiffness_error", "max_drift")


def judged_points(doc: dict, axes: tuple) -> bool:
    """Whether the points go through ``analyze`` one by one (every kind but a 1-DOF grid
    without hardware sections, [uncertainty] or a requirement the closed forms do not
    evaluate; those the closed forms evaluate, with the same checks and verdict)."""
    pointwise = [key for _, key in REQUIREMENT_CHECKS
                 if key is not None and key not in VECTORISED_REQUIREMENTS]
    return (doc["kind"] != "one-dof" or bool(hardware_sections(doc, axes))
            or _has(doc, axes, "uncertainty") or _has(doc, axes, "requirements", pointwise))


def _has(doc: dict, axes: tuple, section: str, keys=None) -> bool:
    """The case or a grid axis sets ``section`` (one of ``keys`` of it, where given)."""
    given = set(doc.get(section) or {}) | {a.key for a in axes if a.section == section}
    return bool(given if keys is None else given & set(keys))


def model_error_names(doc: dict, axes: tuple) -> tuple[str, ...]:
    """plant_stable for a miscalibrated [sensor], and the robust checks of [uncertainty]."""
    return ((("plant_stable",) if _has(doc, axes, "sensor", CALIBRATION_KEYS) else ())
            + (ROBUST_CHECKS if _has(doc, axes, "uncertainty") else ()))


def requirement_names(doc: dict, axes: tuple) -> tuple[str, ...]:
    """The [requirements] checks every point reports (an optional one where the case or
    an axis sets its key), then contact_stiffness_margin where body contacts are required."""
    given = set((doc.get("requirements") or {})) | {a.key for a in axes
                                                     if a.section == "requirements"}
    names = tuple(name for name, key in REQUIREMENT_CHECKS if key is None or key in given)
    required = (doc.get("requirements") or {}).get("contacts") == "required"
    return names + (("contact_stiffness_margin",) if required and doc["kind"] != "one-dof"
                    else ())


def hardware_sections(doc: dict, axes: tuple) -> tuple[str, ...]:
    """The [implementation], [plant] and [sensor] sections the sweep's points have."""
    swept = {a.section for a in axes}
    return tuple(name for name in HARDWARE_CHECKS if doc.get(name) or name in swept)


def sweep_columns(doc: dict, axes: tuple) -> tuple[tuple, tuple]:
    """(all columns, check columns) of a sweep of this case."""
    checks = (check_names(doc) + tuple(c for name in hardware_sections(doc, axes)
                                       for c in HARDWARE_CHECKS[name])
              + requirement_names(doc, axes) + model_error_names(doc, axes))
    checks = tuple(dict.fromkeys(checks))  # an [environment] already has the margin's column
    stiffness = (("effective_stiffness",) if doc["kind"] == "one-dof" else
                 tuple(f"effective_stiffness_{a}" for a in task_axes_of(doc)))
    rest = tuple(c for c in checks if c != "stable")
    sampled = ("max_abs_z",) if "implementation" in hardware_sections(doc, axes) else ()
    return (*[a.label for a in axes], "stable", "max_real_eig", *rest, *stiffness,
            *sampled, "verdict"), checks


def check_names(doc: dict) -> tuple[str, ...]:
    """The checks ``analyze`` reports for this kind and variant, in its order."""
    variant = doc["admittance"]["variant"]
    if doc["kind"] == "one-dof":
        return one_dof_checks(variant)
    bound = ("stiffness_bound",) if variant == "compensated" else ()
    null = ("nullspace_stable",) if _redundant(doc) else ()
    return ("positive_gains", "inertia_condition", *bound, "jacobian_condition", "stable",
            *null, "lyapunov_equation", "passive")


def _redundant(doc: dict) -> bool:
    """More joints than task coordinates (the set-point map then has a null-space task)."""
    robot = doc["robot"]
    joints = robot["link_lengths"] if doc["kind"] == "planar" else robot["q0"]
    return len(joints) > len(task_axes_of(doc))
