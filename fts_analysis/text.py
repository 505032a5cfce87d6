"""Plain-text summaries of results, for people at a terminal."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.result import AnalysisResult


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
    bad = [c.name for c in result.checks if not c.passed]
    verdict = (f"PASS: stable, all {len(result.checks)} checks passed" if result.passed
               else f"FAIL: {', '.join(bad)}")
    lines = [f"case: {result.name or '(unnamed)'} ({result.kind}, variant {result.variant})",
             f"verdict: {verdict}", "eigenvalues [1/s]:"]
    lines += _eigenvalue_lines(result.eigenvalues) or ["  (none: the loop is not defined)"]
    eq = ", ".join(f"{k} = {_number(v)}" if k == "q" else f"{k} - x0 = {_number(v)}"
                   for k, v in result.equilibrium.items())
    lines.append(f"equilibrium under F_ext = {_number(np.asarray(force).tolist())}: {eq}")
    lines.append(f"effective stiffness: {_number(result.effective_stiffness)} "
                 f"(desired K_d = {_number(result.desired_stiffness)})")
    lines += _port_lines((result.extra or {}).get("contact_port"))
    lines += _environment_lines((result.extra or {}).get("environment"))
    lines.append("checks:")
    lines += [f"  [{'pass' if c.passed else 'FAIL'}] {c.name}: {c.detail}" for c in result.checks]
    return "\n".join(lines)


def _port_lines(port: dict | None) -> list[str]:
    """The contact port's static stiffness, and what the effective stiffness compares."""
    if not port:
        return []
    lines = ([] if port["point"] == "the tip" else
             [f"  (effective stiffness: {port['effective_stiffness_compares']})"])
    desired = port["perceived"]["desired_compliance_sym_eigs"]
    lines.append(f"perceived at {port['point']}: {port['summary']}; the desired impedance (19) "
                 f"felt there: compliance sym eigenvalues {_number(desired)} m/N")
    return lines


def _environment_lines(environment: dict | None) -> list[str]:
    """The environment stiffness margin at the load's point (continuous, sampled)."""
    if not environment:
        return []
    parts = []
    for name, margin in environment["margin"].items():
        if margin["stiffness"] is None:
            parts.append(f"{name}: no spring up to {margin['cap']:g} N/m destabilizes")
        else:
            direction = _number([round(v, 4) for v in margin["direction"]])
            parts.append(f"{name}: {margin['stiffness']:.4g} N/m along {direction}")
    return [f"environment stiffness margin at {environment['point']} (softest one-directional "
            f"spring that destabilizes): " + "; ".join(parts)]


def simulation_text(result) -> str:
    """A readable summary of a simulation: status, final and peak offsets, cost."""
    lines = [f"simulation: {result.message} ({result.t[-1]:.6g} s simulated, {result.n_rhs} rhs "
             f"evaluations, {result.compute_seconds * 1e3:.3g} ms)"]
    for i, axis in enumerate(result.axes):
        lines.append(f"  {axis}: final offset {result.final_offset[i]:.6g}, peak "
                     f"{result.max_offset[i]:.6g}, desired final {result.desired_final_offset[i]:.6g}")
    return "\n".join(lines)


def sweep_text(result) -> str:
    """How many points are stable and pass, per check, and how fast the sweep ran."""
    points = result.table.shape[0]
    column = {name: result.table[:, result.columns.index(name)] for name in result.columns}
    axes = ", ".join(f"{a.label} {a.values[0]:g} to {a.values[-1]:g} ({a.values.size}"
                     f"{', log' if a.log else ''})" for a in result.axes)
    passing = np.all(np.stack([column[c] > 0 for c in result.check_names]), axis=0)
    lines = [f"sweep ({result.kind}, variant {result.variant}): {axes}",
             f"points: {points}; stable: {int(column['stable'].sum())}; all checks pass: "
             f"{int(passing.sum())}",
             "checks passed at:"]
    lines += [f"  {name}: {int((column[name] > 0).sum())} of {points}"
              for name in result.check_names]
    margin = column["max_real_eig"]
    if np.isfinite(margin).any():
        lines.append(f"largest real part of the eigenvalues: {np.nanmin(margin):.6g} to "
                     f"{np.nanmax(margin):.6g} 1/s")
    design = result.design_margin()
    if None in design["point"].values():
        pass  # the case has no value of its own on an axis: no design point to measure from
    elif design["nearest_failure"] is None:
        lines.append("no grid point fails a check")
    else:
        where = ", ".join(f"{k} = {v:.6g}" for k, v in design["nearest_failure"].items())
        lines.append(f"nearest failing point to the case's own design: {where} (distance "
                     f"{design['distance']:.3g} of the swept range)")
    lines.append(f"computed in {result.compute_seconds:.3g} s "
                 f"({points / max(result.compute_seconds, 1e-12):.3g} points/s)")
    return "\n".join(lines)
