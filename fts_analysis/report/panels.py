"""The pieces of a report section as plain data: parameter, eigenvalue and equilibrium rows,
the panels (sampled, simulation, sensor, contacts, model error, implementation, sweep) and the
figures as inline SVG. parts.py computes them for a case; sections.py renders them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fts_analysis.analysis.contacts import margin_text
from fts_analysis.analysis.run import contact_map
from fts_analysis.case.limits import POINTS_PER_LINK
from fts_analysis.case.schema import unit_of
from fts_analysis.case.sections import STIFFNESS_UNITS, Case
from fts_analysis.case.sections import UNITS as AXIS_UNITS
from fts_analysis.errors import CaseError
from fts_analysis.loops.build import closed_loop
from fts_analysis.loops.sensor import CALIBRATION_KEYS
from fts_analysis.numerics.flow import second_order_matrix
from fts_analysis.plotting.bode import bode_figure
from fts_analysis.plotting.contacts import contact_map_figure
from fts_analysis.plotting.poles import pole_map_figure
from fts_analysis.plotting.response import overlay_figure, response_figure
from fts_analysis.plotting.robustness import drift_figure
from fts_analysis.plotting.sampled import discrete_step_figure, z_plane_figure
from fts_analysis.plotting.svg import figure_svg
from fts_analysis.plotting.sweep import sweep_figure
from fts_analysis.sweep import evaluate as sweep
from fts_analysis.text.robustness import robustness_rows

SYMBOLS = {
    "robot.mass": "M", "robot.link_lengths": "l_i", "robot.link_masses": "m_i",
    "robot.link_inertias": "I_i", "robot.gravity": "g", "robot.q0": "q0", "robot.elbow": "",
    "impedance.inertia": "Λ_d (M_d)", "impedance.damping": "D_d", "impedance.stiffness": "K_d",
    "position_controller.p": "P", "position_controller.d": "D",
    "position_controller.damping_ratio": "ζ", "admittance.variant": "", "admittance.solver": "",
    "load.force": "F_ext", "load.contact_link": "", "load.contact_distance": "",
    "load.step_time": "", "load.duration": "",
}

PAPER_SECTIONS = (
    ("Section III: 1-DOF mass on a base sensor, admittance (13)", "one-dof", []),
    ("Section III: 1-DOF, compensated admittance (18)", "one-dof",
     ["admittance.variant=compensated"]),
    ("Fig. 6: admittance (24), gains L", "paper-L", []),
    ("Fig. 7: admittance (28), gains L", "paper-L",
     ["admittance.variant=compensated", "name=paper arm, gains L, admittance (28)"]),
    ("Fig. 8: admittance (28), gains H", "paper-H",
     ["admittance.variant=compensated", "name=paper arm, gains H, admittance (28)"]),
)


@dataclass(frozen=True)
class ReportSection:
    """One case's results, as plain data for the template."""

    title: str
    case_name: str
    kind: str
    variant: str
    passed: bool
    failures: list
    parameters: list
    eigenvalues: list
    checks: list
    equilibrium: list
    simulation: dict | None
    figures: dict
    sweeps: list
    implementation: dict | None = None
    model_error: dict | None = None
    robustness: dict | None = None  # model_sensitivity and, with [uncertainty], robust_*
    sensor: dict | None = None
    contacts: dict | None = None  # the map of the arm's body (planar and URDF cases)
    anchor: str = "section-1"
    summary: dict | None = None
    measured: dict | None = None
    case_toml: str = ""
    run: object = None  # the SimulationResult, for overlays of several sections' runs
    not_meaningful: str | None = None  # why equilibrium and stiffness are not shown
    sampled: dict | None = None  # the sampled loop: z-plane map, frequency and step response
    warnings: list = field(default_factory=list)  # {name, detail} of analysis/verdict.py
    verdict: str = "pass"  # pass, warn (passed, with warnings) or fail
    captions: dict = field(default_factory=dict)  # per figure (report/captions.py)
    digests: list = field(default_factory=list)  # {what, sha256} of the resolved case, its file


def _format(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        if value and all(isinstance(r, list) for r in value):
            matrix = np.array(value)
            if np.count_nonzero(matrix - np.diag(np.diag(matrix))) == 0:
                return "diag(" + ", ".join(_format(float(v)) for v in np.diag(matrix)) + ")"
            return "[" + "; ".join(", ".join(_format(float(v)) for v in r) for r in value) + "]"
        return "[" + ", ".join(_format(v) for v in value) + "]"
    return str(value)


def parameter_rows(case: Case, document: dict | None = None,
                   origins: dict | None = None) -> list[dict]:
    """Key, symbol, value, unit, origin and source of every resolved case value (of
    ``document``, the case's own with its paths made relative, when given). ``origins``
    (case.document.value_origins) says where a key's value came from: the preset or case
    file, an override, else the schema's default; ``source`` is what [sources] says of it."""
    doc = case.document if document is None else document
    origins = {} if origins is None else origins
    sources = doc.get("sources", {})
    rows = []
    for section, values in doc.items():
        if not isinstance(values, dict) or section == "sources":
            continue
        for key, value in values.items():
            dotted = f"{section}.{key}"
            rows.append({"key": dotted, "symbol": SYMBOLS.get(dotted) or "-",
                         "value": _format(value), "unit": unit_of(case.kind, dotted) or "-",
                         "origin": origins.get(dotted, "default"),
                         "source": sources.get(dotted, "-")})
    return rows


def eigenvalue_rows(eigenvalues: np.ndarray) -> list[dict]:
    rows = []
    for z in sorted(eigenvalues, key=lambda z: (-z.real, z.imag)):
        magnitude = abs(z)
        rows.append({"re": f"{z.real:.6g}", "im": f"{z.imag:.6g}", "wn": f"{magnitude:.6g}",
                     "zeta": f"{-z.real / magnitude:.4g}" if magnitude else "-"})
    return rows


def desired_poles(impedance) -> np.ndarray:
    """Roots of det(Lambda_d s^2 + D_d s + K_d) = 0."""
    return np.linalg.eigvals(second_order_matrix(impedance.inertia, impedance.damping,
                                                 impedance.stiffness))


def equilibrium_rows(case: Case, analysis, axes) -> list[dict]:
    """Per axis: achieved offset, set-point offset, desired F/K, effective and desired stiffness."""
    if analysis.equilibrium.get("x") is None:
        return []
    force = np.atleast_1d(np.asarray(case.load.force, float))
    stiffness = np.atleast_2d(analysis.desired_stiffness)
    desired = np.linalg.solve(stiffness, force)
    x, x_d = np.atleast_1d(analysis.equilibrium["x"]), np.atleast_1d(analysis.equilibrium["x_d"])
    effective = np.atleast_2d(analysis.effective_stiffness)
    return [{"axis": axis, "x": f"{x[i]:.6g}", "x_d": f"{x_d[i]:.6g}",
             "desired": f"{desired[i]:.6g}", "k_eff": f"{effective[i, i]:.6g}",
             "k_d": f"{stiffness[i, i]:.6g}", "unit": AXIS_UNITS.get(axis, "m"),
             "k_unit": STIFFNESS_UNITS[AXIS_UNITS.get(axis, "m")]}
            for i, axis in enumerate(axes)]


def sampled_panel(case: Case, analysis, axes) -> dict | None:
    """The sampled loop as sampled: its eigenvalues z with the unit circle, its frequency
    response up to Nyquist next to the desired one, and the discrete step response (None for
    a continuous design)."""
    if analysis.sampled_eigenvalues is None:
        return None

    period = case.implementation.sample_time
    values = analysis.sampled_eigenvalues
    rows = [{"re": f"{z.real:.6g}", "im": f"{z.imag:.6g}", "abs": f"{abs(z):.6g}",
             "rate": f"{-np.log(abs(z)) / period:.4g}" if abs(z) > 0 else "inf"}
            for z in sorted(values, key=lambda z: (-abs(z), z.imag))]
    figures = {"z_plane": figure_svg(z_plane_figure(values, desired_poles(case.impedance),
                                                    period))}
    if analysis.sampled_frequency_response is not None:
        figures["bode"] = figure_svg(bode_figure(analysis.sampled_frequency_response,
                                                 label=f"achieved, sampled at T = {period:g} s"))
    if analysis.step_response is not None:
        figures["step"] = figure_svg(discrete_step_figure(analysis.step_response, axes))
    largest = float(np.abs(values).max())
    return {"period": f"{period:g}", "rows": rows, "figures": figures,
            "stable": largest < 1.0, "largest": f"{largest:.6g}",
            "nyquist": f"{np.pi / period:.6g}"}


FIGURES = {"poles": pole_map_figure, "bode": bode_figure, "overlay": overlay_figure,
           "drift": drift_figure}


def report_figure(kind: str, *args, **kwargs) -> str:
    """One figure drawn and saved as inline SVG (matplotlib loads on the first figure)."""
    draw = FIGURES.get(kind, response_figure)
    return figure_svg(draw(*args, **kwargs))


def section_figures(case: Case, analysis) -> dict:
    """The pole map and the Bode plot of a case (the step response comes with its run)."""
    figures = {}
    loop = "ideal continuous loop" if case.implementation is not None else "continuous loop"
    if analysis.eigenvalues.size:
        figures["poles"] = report_figure("poles", analysis.eigenvalues,
                                         desired_poles(case.impedance), label=loop)
    if analysis.frequency_response is not None:
        figures["bode"] = report_figure("bode", analysis.frequency_response,
                                        label=f"achieved, {loop}")
    return figures


def rest_wrench(case: Case, run) -> np.ndarray:
    """F_b at rest before the load: the pre-step equilibrium the run carries, else the rigid
    loop's reading at its rest state, no load."""
    if run.rest_base_wrench is not None:
        return run.rest_base_wrench
    loop = closed_loop(case)
    return np.atleast_1d(loop.measured_wrench(loop.rest_state(),
                                              np.zeros(run.base_wrench.shape[1])))


def simulation_panel(run, axes) -> dict:
    """The step response's status and, per axis, final, peak and desired offsets with units."""
    error = run.pose - run.desired_pose
    return {"message": run.message, "success": run.success, "n_rhs": run.n_rhs,
            "rows": [{"axis": a, "unit": AXIS_UNITS.get(a, "m"),
                      "final": f"{run.final_offset[i]:.6g}",
                      "peak": f"{run.max_offset[i]:.6g}",
                      "desired": f"{run.desired_final_offset[i]:.6g}",
                      "error": f"{np.abs(error[:, i]).max():.3g}" if error.size else "-"}
                     for i, a in enumerate(axes)]}


def measurements(case: Case, analysis, run) -> dict:
    """The numbers the paper's claims are judged on (plain floats and lists)."""
    force = np.atleast_1d(np.asarray(case.load.force, float))
    static = np.linalg.solve(np.atleast_2d(analysis.desired_stiffness), force)
    out = {"desired_static": static.tolist(),"stable": bool(analysis.stable),
           "max_real_eig": float(np.max(analysis.eigenvalues.real))
           if analysis.eigenvalues.size else None,
           "checks": {c.name: bool(c.passed) for c in analysis.checks},
           "details": {c.name: c.detail for c in analysis.checks},
           "effective_stiffness": analysis.effective_stiffness,
           "desired_stiffness": analysis.desired_stiffness,
           "series_stiffness": (analysis.extra or {}).get("series_stiffness"),
           "equilibrium": analysis.equilibrium}
    if run is not None and run.t.size:
        error = run.pose - run.desired_pose
        out.update(final_error=error[-1].tolist(), peak_error=np.abs(error).max(0).tolist(),
                   desired_final=run.desired_final_offset.tolist(),
                   final_offset=run.final_offset.tolist(), success=bool(run.success))
    return out


def sensor_panel(values: dict | None) -> dict | None:
    """The compliant sensor: its stiffness, stability on it, and the lowest stable stiffness."""
    if values is None:
        return None
    lowest = values["lowest_stiffness"]
    summary = ("on the compliant sensor the loop is "
               f"{'stable' if values['stable'] else 'not stable'}"
               + (f", down to a sensor stiffness of {_format(lowest)}" if lowest else ""))
    return {"summary": summary, "stiffness": _format(values["stiffness"]),
            "stable": values["stable"],
            "max_real_eig": f"{values['max_real_eig']:.6g}",
            "lowest": "not found (stable down to the search limit)" if lowest is None and
            values["stable"] else ("-" if lowest is None else _format(lowest))}


VERDICT_CLASSES = {"passive": "pass", "soft-only": "warn", "not-passive": "fail"}  # the colours


def contacts_panel(case: Case, points: int = POINTS_PER_LINK) -> dict | None:
    """The contact map (analysis/contacts.py): figure, table and its worst point; by default
    the points `contacts` prints, in its order."""
    if case.kind == "one-dof":
        return None

    result = contact_map(case, points)
    worst = result.worst_point
    if worst is None:  # the loop itself is not stable: no point is mapped
        return {"summary": f"contacts on the arm's body: not mapped ({result.not_stable})",
                "rows": [], "cap": f"{result.cap:g}", "figure": ""}
    counts = result.to_json_dict()["counts"]
    margin = "no spring margin" if worst.margin is None else f"margin {worst.margin:.4g} N/m"
    summary = (f"contacts on the arm's body: {counts['not-passive']} of {len(result.points)} "
               f"points not passive, {counts['soft-only']} stable only for soft environments; "
               f"worst at {worst.label} ({worst.verdict}, min Re G {worst.relative_min_eig:.3g} "
               f"of the peak, {margin})")
    rows = [{"point": f"{k}. {p.label}", "verdict": p.verdict,
             "verdict_class": VERDICT_CLASSES[p.verdict],
             "relative": f"{p.relative_min_eig:.3g}",
             "compliance": f"{p.compliance_min_eig:.3g}",
             "margin": margin_text(p.margin, result.cap)}
            for k, p in enumerate(result.points, start=1)]
    return {"summary": summary, "rows": rows, "cap": f"{result.cap:g}",
            "figure": figure_svg(contact_map_figure(result, title=case.name))}


def model_error_panel(values: dict | None, case: Case, axes) -> dict | None:
    """The [plant] section and what it does: drift per axis, stability."""
    if values is None:
        return None
    given = {**(case.document.get("plant") or {}),
             **{f"sensor.{k}": v for k, v in (case.document.get("sensor") or {}).items()
                if k in CALIBRATION_KEYS}}
    plant = ", ".join(f"{k} = {_format(v)}" for k, v in given.items())
    rows = [{"axis": a, "drift": f"{values['drift'][i]:.6g}",
             "setpoint": f"{values['setpoint_drift'][i]:.6g}"} for i, a in enumerate(axes)]
    drift = ", ".join(f"{a} {values['drift'][i]:.4g}" for i, a in enumerate(axes))
    summary = (f"on the plant ({plant}) the loop is "
               f"{'stable' if values['stable'] else 'not stable'}, drifting by {drift}")
    return {"summary": summary, "plant": plant, "rows": rows, "stable": values["stable"],
            "max_real_eig": f"{values['max_real_eig']:.6g}"}


def robustness_panel(extra: dict) -> dict | None:
    """model_sensitivity per axis and the robustness table of [uncertainty] (text/robustness)."""
    sensitivity = extra.get("model_sensitivity")
    if not sensitivity or sensitivity["mass"] is None:
        return None
    rows = [{"axis": a, "mass": f"{sensitivity['mass'][i]:.4g}",
             "gain": f"{sensitivity['sensor_gain'][i]:.4g}"}
            for i, a in enumerate(sensitivity["axes"])]
    robust = extra.get("robust") or {}
    drift = robust.get("robust_drift") or {}
    figure = (report_figure("drift", drift["curve"], tuple(sensitivity["axes"]),
                            drift.get("limit")) if drift.get("curve") else None)
    return {"sensitivity": rows, "assumes": sensitivity["assumes"],
            "robust": robustness_rows(extra.get("robust")), "figure": figure}


def implementation_panel(sampled: dict | None) -> dict | None:
    """Rows and a one-line summary of the sampled-data analysis (None when continuous)."""
    if sampled is None:
        return None
    period = sampled["sample_time"]

    def margin(value, unit, scale=None):
        if value is None:
            return "beyond the search limit"
        seconds = f" ({value * scale:.4g} s)" if scale else ""
        return f"{value:.6g} {unit}{seconds}"

    cutoff = sampled["filter_cutoff"]
    rows = [
        {"name": "sample time", "value": f"{period:.6g} s ({1.0 / period:.6g} Hz)"},
        {"name": "F_b low-pass", "value": "none" if cutoff is None else
         f"{cutoff:g} Hz, {sampled['filter_order']} first-order section(s)"},
        {"name": "transport delay", "value": f"{sampled['delay']} samples"},
        {"name": "largest |z| of the sampled loop",
         "value": f"{sampled['max_abs_eigenvalue']:.6g}"},
        {"name": "largest stable delay", "value": margin(sampled["largest_delay"], "samples",
                                                         period)},
        {"name": "largest stable sample time", "value": margin(sampled["largest_sample_time"],
                                                               "s")},
    ]
    if sampled["max_abs_eigenvalue"] >= 1.0:
        return {"rows": rows[:4], "summary": f"sampled at {period:g} s the loop is unstable "
                f"(largest |z| = {sampled['max_abs_eigenvalue']:.6g})"}
    summary = (f"sampled at {period:g} s: stable up to a delay of "
               f"{margin(sampled['largest_delay'], 'samples', period)} and a sample time of "
               f"{margin(sampled['largest_sample_time'], 's')}")
    return {"rows": rows, "summary": summary}


def sweep_panel(case: Case, index: int, spec: dict) -> dict:
    """One feasibility map of a case's ``[[sweeps]]``: heat map and counts per check."""
    try:
        axes = sweep.parse_grids(spec["grid"], case.document, spec["log"], plot="svg",
                                 table=False)
    except CaseError as err:
        raise CaseError(f"case key 'sweeps[{index}]': {err}") from None
    result = sweep.stream_sweep(case.document, axes, grids=True)  # no table: counts and grids
    boundaries = sweep.analytic_boundaries(result, case.document)
    points = result.points
    rows = [{"name": name, "passed": passed, "points": points}
            for name, passed in result.check_counts]
    axes_text = ", ".join(f"{a.label} from {a.values[0]:g} to {a.values[-1]:g} "
                          f"({a.values.size} points{', log' if a.log else ''})" for a in axes)
    return {"title": spec["title"] or f"Feasibility map over {' and '.join(a.label for a in axes)}",
            "axes": axes_text, "rows": rows, "boundaries": list(boundaries),
            "figure": figure_svg(sweep_figure(result, boundaries))}
