"""Plain text of the robot as it is: model_sensitivity (every design) and the robustness table
of a case with [uncertainty] (analysis/robust.py)."""

from __future__ import annotations

from fts_analysis.analysis.robust import point_text


def _value(value) -> str:
    return "none (no equilibrium)" if value is None else f"{value:.4g}"


def sensitivity_line(sensitivity: dict | None) -> list[str]:
    """One line: the tip's motion per 1 % mass error and per 1 % sensor-gain error."""
    if not sensitivity:
        return []
    axes = sensitivity["axes"]
    if sensitivity["mass"] is None:
        return [f"model sensitivity: not meaningful ({sensitivity['reason']})"]

    def per(values):
        return ", ".join(f"{a} {v:.3g}" for a, v in zip(axes, values))

    return [f"model sensitivity (unloaded tip motion [m, rad] per 1 % error, "
            f"{sensitivity['assumes']}): mass {per(sensitivity['mass'])}; sensor gain "
            f"{per(sensitivity['sensor_gain'])}"]


def robustness_rows(robust: dict | None) -> list[dict]:
    """The robustness table: one row per robust check (one per requirement of
    robust_requirements): check, method, evaluations, worst value, worst point."""
    if not robust:
        return []
    rows = []
    for name in ("robust_stable", "robust_drift"):
        entry = robust[name]
        rows.append({"check": name, "method": entry["method"],
                     "evaluations": entry["evaluations"],
                     "value": _value(entry["worst"]["value"]),
                     "at": point_text(entry["worst"]["values"])})
    requirements = robust["robust_requirements"]
    for name, entry in requirements["worst"].items():
        rows.append({"check": f"robust_requirements: {name}", "method": requirements["method"],
                     "evaluations": requirements["evaluations"],
                     "value": f"slack {_value(entry['value'])}"
                     + ("" if entry["passed"] else " (fails)"),
                     "at": point_text(entry["values"])})
    return rows


def robustness_lines(extra: dict | None) -> list[str]:
    """The sensitivity line and, with [uncertainty], the robustness table as text."""
    extra = extra or {}
    lines = sensitivity_line(extra.get("model_sensitivity"))
    rows = robustness_rows(extra.get("robust"))
    if rows:
        count = len(extra["robust"]["parameters"])
        lines.append(f"robustness over [uncertainty] ({count} uncertain parameters; "
                     "bound: exact to first order over the box, search: the worst point "
                     "found):")
        lines += [f"  {r['check']}: worst {r['value']} at {r['at']} ({r['method']}, "
                  f"{r['evaluations']} evaluations)" for r in rows]
    return lines
