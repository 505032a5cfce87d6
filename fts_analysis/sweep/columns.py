"""The columns of a sweep table: the grid's axes, stability, every check the case's
``analyze`` reports (those of its [implementation], [plant], [sensor] and [environment] too),
the effective stiffness and, sampled, the largest |z|."""

from __future__ import annotations

from fts_analysis.analysis.one_dof_batch import check_names as one_dof_checks
from fts_analysis.case.sections import task_axes_of

HARDWARE_CHECKS = {  # in the order analyze appends them
    "implementation": ("sampled_stable", "delay_margin", "sample_time_margin"),
    "plant": ("plant_stable",),
    "sensor": ("compliant_stable", "sensor_stiffness_margin"),
    "environment": ("coupled_stable", "environment_stiffness_margin"),
}


def hardware_sections(doc: dict, axes: tuple) -> tuple[str, ...]:
    """The [implementation], [plant] and [sensor] sections the sweep's points have."""
    swept = {a.section for a in axes}
    return tuple(name for name in HARDWARE_CHECKS if doc.get(name) or name in swept)


def sweep_columns(doc: dict, axes: tuple) -> tuple[tuple, tuple]:
    """(all columns, check columns) of a sweep of this case."""
    checks = check_names(doc) + tuple(c for name in hardware_sections(doc, axes)
                                      for c in HARDWARE_CHECKS[name])
    stiffness = (("effective_stiffness",) if doc["kind"] == "one-dof" else
                 tuple(f"effective_stiffness_{a}" for a in task_axes_of(doc)))
    rest = tuple(c for c in checks if c != "stable")
    sampled = ("max_abs_z",) if "implementation" in hardware_sections(doc, axes) else ()
    return (*[a.label for a in axes], "stable", "max_real_eig", *rest, *stiffness,
            *sampled), checks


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
    if doc["kind"] == "planar":
        return len(robot["link_lengths"]) > 3
    return len(robot["q0"]) > (6 if robot.get("task", "spatial") == "spatial" else 3)
