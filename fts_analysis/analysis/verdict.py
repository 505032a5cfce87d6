"""The three verdicts: ``pass``, ``warn`` (every check passes, but something a reviewer must
see holds) and ``fail``, with the warnings behind ``warn``.

Warnings are listed whatever the verdict (a failing design still shows its thin margins):

- ``sampling``: the design was judged as an ideal continuous controller only; the warning
  quotes ``sample_time_limit``, the largest sample time at which it stays stable;
- ``thin_<check>``: a check passes with a normalised slack below ``requirements.thin_margin``
  (``slack`` says what each check's slack is measured against);
- ``joint_limits``: at the equilibrium under the case's load a joint of a URDF arm is nearer
  its ``<limit>`` than ``requirements.joint_limit_margin`` (default 5 %) of its range
  (analysis/joint_limits.py);
- ``body_contacts``: a point of the arm's body gives way to a contact spring softer than
  ``requirements.min_contact_stiffness`` (with ``requirements.contacts = "required"`` this is
  the failing check ``contact_stiffness_margin`` instead).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from fts_analysis.analysis.body_scan import BodyMargins
from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.requirements import requirements_of

VERDICTS = ("pass", "warn", "fail")


@dataclass(frozen=True)
class DesignWarning:
    """Something a reviewer must see: ``name`` (the cause), ``detail`` (one line, the cause
    first), ``values`` (plain numbers)."""

    name: str
    detail: str
    values: dict = field(default_factory=dict)

    def to_json_dict(self) -> dict:
        return {"name": self.name, "detail": self.detail, "values": self.values}


def verdict_of(passed: bool, warnings) -> str:
    """``fail`` unless every check passed; then ``warn`` where a warning holds, else ``pass``."""
    if not passed:
        return "fail"
    return "warn" if warnings else "pass"


def _ratio(value, reference) -> float | None:
    if value is None or reference is None or reference <= 0:
        return None
    return float(value) / float(reference) - 1.0


def slack(check: Check) -> float | None:
    """How far a check is inside its limit, relative to what it is measured against (0 at the
    limit, negative beyond it); None for checks without a limit (stability, passivity, ...):

    - sample_time_margin: T*/T - 1; delay_margin: (d* - d) / (d + 1) (d + 1: the case's delay
      and the sample every sampled loop waits);
    - sample_time_margin_requirement: T* / (T (1 + limit)) - 1; delay_margin_requirement:
      (margin - limit) / (limit + 1);
    - environment_stiffness_margin: k* / k - 1, k the environment's stiffest direction or the
      required minimum, whichever is larger; sensor_stiffness_margin: 1 / scale - 1 (scale:
      the lowest stable share of the sensor's stiffness); contact_stiffness_margin: k* /
      min_contact_stiffness - 1;
    - response_fidelity, stiffness_error, drift: 1 - value / limit; decay_rate: ratio /
      limit - 1.
    """
    v = check.values or {}
    name = check.name
    if name == "sample_time_margin":
        return _ratio(v.get("largest"), v.get("value"))
    if name == "delay_margin":
        if v.get("largest") is None:
            return None
        return (v["largest"] - v["value"]) / (v["value"] + 1.0)
    if name == "sample_time_margin_requirement":
        if v.get("margin") is None:
            return None
        return (1.0 + v["margin"]) / (1.0 + v["limit"]) - 1.0
    if name == "delay_margin_requirement":
        if v.get("margin") is None:
            return None
        return (v["margin"] - v["limit"]) / (v["limit"] + 1.0)
    if name == "environment_stiffness_margin":
        references = [k for k in (v.get("environment_stiffness"), v.get("required")) if k]
        return _ratio(v.get("margin"), max(references)) if references else None
    if name == "sensor_stiffness_margin":
        return None if not v.get("scale") else 1.0 / v["scale"] - 1.0
    if name == "contact_stiffness_margin":
        return _ratio(v.get("margin"), v.get("required"))
    if name in ("response_fidelity", "stiffness_error", "drift"):
        value = v.get("drift" if name == "drift" else "error")
        if value is None or not v.get("limit"):
            return None
        return 1.0 - float(value) / float(v["limit"])
    if name == "decay_rate":
        return _ratio(v.get("ratio"), v.get("limit"))
    return None


def thin_margins(checks, thin: float) -> list[DesignWarning]:
    """``thin_<check>`` for every passing check whose slack is below ``thin``."""
    warnings = []
    for check in checks:
        room = slack(check)
        if check.passed and room is not None and room < thin:
            warnings.append(DesignWarning(
                f"thin_{check.name}", f"thin margin: {check.name} passes with a slack of "
                f"{room:.3g} (below requirements.thin_margin = {thin:g}): {check.detail}",
                {"check": check.name, "slack": room, "thin_margin": thin}))
    return warnings


def sampling_warning(limit: dict | None) -> DesignWarning:
    """``sampling``: judged continuous only; quotes the sample-time limit where known."""
    seconds = None if limit is None else limit.get("seconds")
    if seconds is not None:
        quoted = (f"implemented with [implementation]'s defaults it stays stable up to a "
                  f"sample time of {seconds * 1e3:.4g} ms (sample_time_limit)")
    elif limit is not None and limit.get("reason"):
        quoted = f"sample_time_limit: {limit['reason']}"
    else:
        quoted = "its sample-time limit was not computed here"
    return DesignWarning("sampling", "judged as an ideal continuous controller only: "
                         f"{quoted}; add [implementation] to judge it as it runs",
                         {"sample_time_limit": seconds})


def body_contacts(margins: BodyMargins | None, minimum: float, required: bool,
                  why_none: str = "the loop is not stable"):
    """(the check ``contact_stiffness_margin`` or None, the ``body_contacts`` warning or
    None): the softest point of the body scan against ``minimum`` [N/m]. The check exists only
    when ``required``; then no warning is given for the same finding."""
    if margins is None:
        if not required:
            return None, None
        return Check("contact_stiffness_margin", False, f"no body-contact margins: {why_none}",
                     {"margin": None, "required": minimum}), None
    below = [i for i, m in enumerate(margins.margins) if m is not None and m < minimum]
    softest = margins.softest()
    values = {"margin": None if softest is None else margins.margins[softest],
              "point": None if softest is None else margins.labels[softest],
              "direction": None if softest is None else margins.directions[softest],
              "required": minimum, "points_below": len(below), "points": len(margins.labels),
              "cap": margins.cap}
    if softest is None:
        found = (f"no spring up to {margins.cap:g} N/m destabilizes any of the "
                 f"{len(margins.labels)} body points")
    else:
        direction = [round(float(d), 3) for d in margins.directions[softest]]
        found = (f"{len(below)} of {len(margins.labels)} body points give way to a contact "
                 f"spring softer than {minimum:g} N/m; the softest: "
                 f"{margins.margins[softest]:.4g} N/m at {margins.labels[softest]} along "
                 f"{direction}")
    if required:
        return Check("contact_stiffness_margin", not below, found, values), None
    if not below:
        return None, None
    return None, DesignWarning("body_contacts", f"a soft touch destabilizes the arm: {found} "
                               "(requirements.min_contact_stiffness)", values)


def joint_limits_warning(limits: dict | None) -> DesignWarning | None:
    """``joint_limits``: the loaded equilibrium is inside the margin of a joint limit (the
    ``joint_limits`` JSON of analysis/joint_limits.limit_distances), or None."""
    if not limits or not limits.get("within_margin"):
        return None
    others = len(limits["within_margin"]) - 1
    also = f" ({others} more joint{'s' if others > 1 else ''} inside the margin)" if others else ""
    unit = limits["unit"]
    return DesignWarning(
        "joint_limits", f"near a joint limit: under the load '{limits['joint']}' settles at "
        f"{limits['position']:.4g} {unit}, {limits['distance']:.3g} {unit} from its "
        f"{limits['side']} limit {limits['limit']:.4g} {unit} ({limits['share']:.1%} of its "
        f"range, below requirements.joint_limit_margin = {limits['margin_share']:g}){also}; "
        "move robot.q0 away from it",
        {k: limits[k] for k in ("joint", "position", "side", "limit", "distance", "share",
                                "margin_share", "within_margin")})


def judged(result, case, margins: BodyMargins | None, why_none: str = "not scanned"):
    """``result`` with its warnings, and the check contact_stiffness_margin where the case
    requires it (``margins``: the body scan, None where it did not run, ``why_none`` says
    why)."""
    req = requirements_of(case.document)
    extra = dict(result.extra or {})
    warnings = []
    if case.implementation is None:
        warnings.append(sampling_warning(extra.get("sample_time_limit")))
    checks = tuple(result.checks)
    if case.kind != "one-dof" and req.contacts != "off":
        check, warning = body_contacts(margins, req.min_contact_stiffness,
                                       req.contacts == "required", why_none)
        checks += (check,) if check is not None else ()
        warnings += [warning] if warning is not None else []
        extra["body_contacts"] = (None if margins is None else
                                  {"labels": list(margins.labels),
                                   "margins": list(margins.margins), "cap": margins.cap,
                                   "required": req.min_contact_stiffness})
    limits = joint_limits_warning(extra.get("joint_limits"))
    warnings += [limits] if limits is not None else []
    warnings += thin_margins(checks, req.thin_margin)
    return replace(result, checks=checks, warnings=tuple(warnings), extra=extra)
