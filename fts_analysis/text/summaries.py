"""Plain-text summaries of results, for people at a terminal."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.contacts import cap_text
from fts_analysis.analysis.result import AnalysisResult
from fts_analysis.case.sections import PLANAR_TASK, SPATIAL_TASK, STIFFNESS_UNITS
from fts_analysis.case.sections import UNITS as LENGTH_UNITS
from fts_analysis.text.layout import duration, fit
from fts_analysis.text.robustness import robustness_lines

AXES = {1: ("x",), 3: PLANAR_TASK, 6: SPATIAL_TASK}
FORCE_UNITS = {"m": "N", "rad": "N m"}


def _axes_of(result: AnalysisResult, size: int) -> tuple[str, ...]:
    response = result.frequency_response
    if response is not None and len(response.axes) == size:
        return tuple(response.axes)
    return AXES.get(size, tuple(f"x{i + 1}" for i in range(size)))


def _with_units(values, units) -> str:
    """A vector on one line, each entry with its unit: [0.01 m, 6e-05 m, 2.8e-05 rad]."""
    values = np.atleast_1d(np.asarray(values, dtype=float))
    parts = [f"{v:.6g} {u}" for v, u in zip(values, units)]
    return parts[0] if len(parts) == 1 else "[" + ", ".join(parts) + "]"


def matrix_lines(matrix, row_names, indent: str = "  ") -> list[str]:
    """A matrix as aligned rows, each named (x, y, ...)."""
    cells = [[f"{v:.6g}" for v in row] for row in np.atleast_2d(matrix)]
    width = max(len(c) for row in cells for c in row)
    name_width = max(len(n) for n in row_names)
    return [f"{indent}{name.ljust(name_width)}  " + "  ".join(c.rjust(width) for c in row)
            for name, row in zip(row_names, cells)]


def _equilibrium_lines(result: AnalysisResult, force) -> list[str]:
    force = np.atleast_1d(np.asarray(force, dtype=float))
    axes = _axes_of(result, force.size)
    units = [LENGTH_UNITS.get(a, "m") for a in axes]
    parts = []
    for key, value in result.equilibrium.items():
        if value is None:
            parts.append(f"{key} undefined")
        elif key == "q":
            parts.append(f"q = {_with_units(value, ['rad'] * len(np.atleast_1d(value)))}")
        else:
            parts.append(f"{key} - x0 = {_with_units(value, units)}")
    loads = _with_units(force, [FORCE_UNITS[u] for u in units])
    return [f"equilibrium under F_ext = {loads}:", *[f"  {part}" for part in parts]]


def _stiffness_lines(result: AnalysisResult) -> list[str]:
    effective, desired = result.effective_stiffness, result.desired_stiffness
    if effective is None:
        return ["effective stiffness: undefined (the loop is not stable or not defined)"]
    matrix = np.atleast_2d(np.asarray(effective, dtype=float))
    axes = _axes_of(result, matrix.shape[0])
    units = [STIFFNESS_UNITS[LENGTH_UNITS.get(a, "m")] for a in axes]
    if matrix.size == 1:
        return [f"effective stiffness: {matrix[0, 0]:.6g} {units[0]} (desired K_d = "
                f"{float(np.atleast_2d(desired)[0, 0]):.6g} {units[0]})"]
    diagonal = np.diag(np.atleast_2d(np.asarray(desired, dtype=float)))
    return ([f"effective stiffness (dx/dF_ext)^-1, rows {', '.join(axes)} "
             f"[{', '.join(dict.fromkeys(units))}]:"] + matrix_lines(matrix, axes)
            + [f"  desired K_d = diag{_with_units(diagonal, units)}"])


def _eigenvalue_lines(eigenvalues: np.ndarray) -> list[str]:
    lines = []
    for z in sorted(eigenvalues, key=lambda z: (z.real, -z.imag)):
        if z.imag < 0 and np.conj(z) in eigenvalues:
            continue
        pair = f" ± {abs(z.imag):.6g}j" if z.imag != 0 else ""
        lines.append(f"  {z.real:.6g}{pair}")
    return lines


def _number(value) -> str:
    if value is None:
        return "undefined"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_number(v) for v in value) + "]"
    return f"{value:.6g}"


def analysis_text(result: AnalysisResult, force: float) -> str:
    """A readable report of an analysis: verdict, eigenvalues, equilibrium, stiffness, checks."""
    sampled = result.sampled_eigenvalues is not None
    lines = [f"case: {result.name or '(unnamed)'} ({result.kind}, variant {result.variant})",
             *verdict_lines(result)]
    if sampled:  # the robot as it runs first; the ideal continuous loop beside it
        lines += _sampled_lines(result)
    lines.append("eigenvalues [1/s]" + (" of the ideal continuous loop:" if sampled else ":"))
    lines += _eigenvalue_lines(result.eigenvalues) or ["  (none: the loop is not defined)"]
    load = _number(np.asarray(force).tolist())
    if result.not_meaningful:
        lines.append(f"equilibrium under F_ext = {load}: not meaningful ({result.not_meaningful})")
        lines.append(f"effective stiffness: not meaningful (desired K_d = "
                     f"{_number(result.desired_stiffness)})")
    else:
        lines += _equilibrium_lines(result, force)
        lines += _stiffness_lines(result)
    lines += _port_lines((result.extra or {}).get("contact_port"))
    lines += _environment_lines((result.extra or {}).get("environment"))
    lines += robustness_lines(result.extra)
    lines.append("checks:")
    lines += [f"  [{'pass' if c.passed else 'FAIL'}] {c.name}: {c.detail}" for c in result.checks]
    return fit(lines)


def verdict_lines(result) -> list[str]:
    """The verdict banner (PASS, WARN or FAIL), then one line per failing check and one per
    warning, each with its cause (the value, the limit and where); warnings are listed
    whatever the verdict."""
    bad = [c.name for c in result.checks if not c.passed] or ["the run stopped"]
    count = len(result.checks)
    banner = {"pass": f"PASS: stable, all {count} checks passed",
              "warn": f"WARN: all {count} checks passed, with {len(result.warnings)} "
                      f"warning{'s' if len(result.warnings) != 1 else ''}",
              "fail": f"FAIL: {', '.join(bad)}"}[result.verdict]
    return [f"verdict: {banner}",
            *[f"  FAIL {c.name}: {c.detail}" for c in result.checks if not c.passed],
            *[f"  warning {w.name}: {w.detail}" for w in result.warnings]]


def _port_lines(port: dict | None) -> list[str]:
    """The contact port's static stiffness, and what the effective stiffness compares."""
    if not port:
        return []
    lines = ([] if port["point"] == "the tip" else
             [f"  (effective stiffness: {port['effective_stiffness_compares']})"])
    desired = port["perceived"]["desired_compliance_sym_eigs"]
    lines += [f"perceived at {port['point']}: {port['summary']}",
              f"  the desired impedance (19) felt there: compliance sym eigenvalues "
              f"{_number(desired)} m/N"]
    return lines


def _environment_lines(environment: dict | None) -> list[str]:
    """The environment stiffness margin at the load's point (continuous, sampled)."""
    if not environment:
        return []
    lines = [f"environment stiffness margin at {environment['point']} (the softest "
             "one-directional spring that destabilizes):"]
    for name, margin in environment["margin"].items():
        if margin["stiffness"] is None:
            lines.append(f"  {name}: none up to {cap_text(margin['cap'])} N/m (no spring up to "
                         "the cap destabilizes)")
        else:
            direction = _number([round(v, 4) for v in margin["direction"]])
            lines.append(f"  {name}: {margin['stiffness']:.4g} N/m along {direction}")
    return lines


def _sampled_lines(result: AnalysisResult) -> list[str]:
    """The sampled loop: discrete eigenvalues z (with |z| and ln|z|/T) and its step response."""
    period = (result.extra or {}).get("sampled", {}).get("sample_time")
    lines = [f"eigenvalues z of the loop sampled at T = {period:g} s (|z| < 1 is stable; decay "
             "-ln|z|/T [1/s]):"]
    values = result.sampled_eigenvalues
    rows = []
    for z in sorted(values, key=lambda z: -abs(z))[:12]:
        if z.imag < 0 and np.conj(z) in values:
            continue
        pair = f"± {abs(z.imag):.6g}j" if z.imag != 0 else ""
        rate = -np.log(abs(z)) / period if abs(z) > 0 else np.inf
        rows.append((f"{z.real:.6g}", pair, f"|z| = {abs(z):.6g}", f"decay {rate:.4g}"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)] if rows else []
    lines += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    if values.size > 12:
        lines.append(f"  ... ({values.size} in all; the 12 largest |z| shown)")
    response = result.step_response
    if response is not None:
        peak = np.abs(response.achieved).max(axis=0)
        wanted = np.abs(response.desired).max(axis=0)
        axes = (result.frequency_response.axes if result.frequency_response is not None
                else tuple(str(i) for i in range(peak.size)))
        lines.append(f"step response sampled at T = {period:g} s (exact at the samples), peak "
                     "|x - x0|:")
        lines += [f"  {a:<4} {p:.4g} {LENGTH_UNITS.get(a, 'm')} (desired {w:.4g} "
                  f"{LENGTH_UNITS.get(a, 'm')})" for a, p, w in zip(axes, peak, wanted)]
    return lines


def simulation_text(result) -> str:
    """A readable summary of a simulation: status, final and peak offsets, cost."""
    lines = [f"simulation: {result.message} ({duration(result.t[-1])} simulated, {result.n_rhs} "
             f"rhs evaluations, {duration(result.compute_seconds)})"]
    for i, axis in enumerate(result.axes):
        unit = LENGTH_UNITS.get(axis, "m")
        lines.append(f"  {axis}: final offset {result.final_offset[i]:.6g} {unit}, peak "
                     f"{result.max_offset[i]:.6g} {unit}, desired final "
                     f"{result.desired_final_offset[i]:.6g} {unit}")
    if result.checks:
        lines += verdict_lines(result)
        lines.append("checks:")
        lines += [f"  [{'pass' if c.passed else 'FAIL'}] {c.name}: {c.detail}"
                  for c in result.checks]
        lines += [f"  [not evaluated] {name}: {why}"
                  for name, why in (result.not_evaluated or {}).items()]
    return fit(lines)
