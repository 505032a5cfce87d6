"""The case-key reference, docs/reference/case-keys.md, generated from the schema.

Every section and key a case file may hold, per kind, with its type, unit, default and allowed
range as the schema's field objects state them, and the paper's symbol from a hand-written
table keyed by dotted key (a key missing from that table gets "—"). The committed file is
checked against this generator's output by a test; regenerate it with

    python -m fts_analysis.case.reference

which writes ``docs/reference/case-keys.md`` under the repository root (the folder holding
``pyproject.toml``, found upward from this file, else the current folder; or the folder given
as the first argument).
"""

from __future__ import annotations

import sys
from pathlib import Path

from fts_analysis.case.schema import (
    MAGNITUDE,
    SCHEMAS,
    SWEEP_KEYS,
    TINY,
    TOP_LEVEL,
    ArgumentTable,
    Boolean,
    Choice,
    Integer,
    Matrix,
    Number,
    NumberOrVector,
    NumberTable,
    Points,
    Stiffness,
    Text,
    Vector,
)

REGENERATE = "python -m fts_analysis.case.reference"
OUTPUT = Path("docs") / "reference" / "case-keys.md"
NONE = "—"

# The paper's symbol of a key, with the equations (or table, figure) where it appears.
SYMBOLS = {
    "robot.mass": "M (8), Table I",
    "robot.link_lengths": "Fig. 5 (0.5 m each)",
    "robot.link_masses": "Fig. 5 (a point mass at each link's centre)",
    "robot.gravity": "enters g(q) (4) and g_b(q) (5)",
    "robot.q0": "q_0: x_0 = f(q_0), the virtual equilibrium of (19)",
    "robot.end_effector": "x = f(q), the pose of (19)",
    "robot.sensor_frame": "the frame of F_b (5)",
    "impedance.inertia": "Λ_d / M_d (11), (19)",
    "impedance.damping": "D_d (11), (19)",
    "impedance.stiffness": "K_d (11), (19)",
    "impedance.damping_ratio": "ζ_d: D_d by double diagonalization of M_d, K_d [23]",
    "position_controller.p": "P (7), (25)",
    "position_controller.d": "D (7), (25)",
    "position_controller.damping_ratio": "ζ (Sec. V: 0.7, double diagonalization [23])",
    "admittance.variant": "(13)/(24) basic, (18)/(28) compensated",
    "admittance.solver": "q̂(q_d, x_0) of (27)",
    "load.force": "F_ext (11), (19); τ_ext,m = J_c^T F_ext off the tip (2)",
    "load.contact_link": "the contact point of τ_ext (2)",
    "load.contact_distance": "the contact point of τ_ext (2)",
    "load.contact_frame": "the contact point of τ_ext (2)",
    "load.contact_point": "the contact point of τ_ext (2)",
}

# What a key is, in a few words (a key missing here gets "—").
MEANINGS = {
    "kind": "the case kind: which robot model and which sections",
    "name": "a name for texts and reports",
    "robot.mass": "the mass on the sensor",
    "robot.link_lengths": "one per link; 3 or more (more: redundant)",
    "robot.link_masses": "point masses at the link centres, one per link",
    "robot.link_inertias": "about the link centres, one per link (default 0)",
    "robot.gravity": "planar: along -y; urdf: a vector in the base frame",
    "robot.q0": "the rest configuration, one angle per joint left free; x_0 = f(q0)",
    "robot.elbow": '"up": q2 <= 0, "down": q2 >= 0 (default: from q0)',
    "robot.urdf": "a path relative to the case file, file://... or package://PKG/...",
    "robot.base_link": "x, J and gravity are in this frame",
    "robot.end_effector": "any URDF link or frame",
    "robot.sensor_frame": "F_b's axes and moment origin (default base_link)",
    "robot.task": "spatial (x, y, z, rx, ry, rz), planar (x, y, phi_z) or position (x, y, "
                  "z: a 3-D force at the tip, the orientation free)",
    "robot.locked_joints": "joints fixed at these values (the reduced model)",
    "robot.xacro_args": "arguments of a xacro robot.urdf (xacro's name:=value), over the "
                        "file's <xacro:arg> defaults",
    "impedance.inertia": "desired inertia (a matrix: one row per task coordinate)",
    "impedance.damping": "desired damping (or give damping_ratio; not both)",
    "impedance.damping_ratio": "1-DOF: D_d = 2 ratio sqrt(M_d K_d); else M_d = Q^T Q, "
                               "K_d = Q^T K0 Q, D_d = Q^T 2 ratio K0^1/2 Q",
    "impedance.stiffness": "desired stiffness",
    "position_controller.p": "PD stiffness gain (a matrix: one row per joint)",
    "position_controller.d": "PD damping gain; takes precedence over damping_ratio",
    "position_controller.damping_ratio": "1-DOF: D = 2 ratio sqrt(P M); else double "
                                         "diagonalization against M(q)",
    "admittance.variant": "the admittance law",
    "admittance.solver": '"first-order" (the paper\'s) or "exact" (Newton)',
    "load.force": "the constant load stepped on at step_time (at the tip unless a contact "
                  "is given)",
    "load.step_time": "when the load steps on (before duration)",
    "load.duration": "the length of the simulated run",
    "load.contact_link": "the link the load acts on (1 = next to the base)",
    "load.contact_distance": "from that link's joint, at most its length (default: its "
                             "length, the link's far end); needs contact_link",
    "load.contact_frame": "a physical wrench (base axes) at a point of this frame",
    "load.contact_point": "the point in contact_frame's axes (default its origin)",
    "implementation.sample_time": "the admittance's period (set-points held, ZOH); at most "
                                  "1 s; required by the other keys",
    "implementation.pd_sample_time": "the joint PD sampled too: sample_time / a whole "
                                     "number, at most 1000 steps (default: continuous PD)",
    "implementation.filter_cutoff": "a low-pass on F_b",
    "implementation.filter_order": "first-order sections of that low-pass: 1 or 2",
    "implementation.delay": "a transport delay of F_b",
    "plant.mass": "the true mass",
    "plant.link_masses": "the true link masses",
    "plant.mass_scale": "every link's mass scaled",
    "plant.payload": "an unmodelled point mass at the tip / end effector",
    "plant.com": "each moving link's centre of mass off where the model puts it, in the "
                 "link's frame: one [x, y] per link (planar, x along the link) or one "
                 "[x, y, z] per joint's body (urdf, in the joint's frame)",
    "plant.payload_com": "the payload's mass off the end effector frame's origin, in that "
                         "frame's axes (planar: x along the last link, y across it; urdf: x, "
                         "y, z); default at the origin",
    "plant.pd_gain": "the plant's joint PD gains P and D off by (1 + pd_gain), as a servo's "
                     "torque-constant error makes them (gravity compensation exact)",
    "sensor.stiffness": "a compliant sensor: one spring per wrench axis (3 planar, 6 spatial)",
    "sensor.damping": "one damper per wrench axis",
    "sensor.base_mass": "the moving plate (and any base link above it)",
    "sensor.base_inertia": "about each rotation axis",
    "sensor.gain": "the sensor's scale error: reads (1 + gain) F_b; a number (every axis) "
                   "or one per wrench axis (a [sensor] of calibration keys alone keeps the "
                   "base rigid)",
    "sensor.misalignment": "the sensor turned against the frame the controller assumes "
                           "(planar: one angle about z; spatial, position: a rotation "
                           "vector), at most pi/2",
    "sensor.bias": "a constant offset of the reading; a number (every axis) or one per axis",
    "uncertainty.link_masses": "each link's mass within +-this share of the plant's, "
                               "independently (a number for all, or one per link)",
    "uncertainty.masses": "each link's mass within +-this of the plant's, independently (a "
                          "number for all, or one per link); planar only; no mass may reach "
                          "0 in the set",
    "uncertainty.com": "plant.com within +-this on every axis of every link, independently "
                       "(a number for all, or one per link)",
    "uncertainty.mass_scale": "every mass by one common factor within +-this share",
    "uncertainty.payload": "the payload at the tip within +-this of the plant's (>= 0)",
    "uncertainty.payload_com": "plant.payload_com within +-this per axis (a number for all, "
                               "or one per axis: planar 2, urdf 3); needs a payload",
    "uncertainty.sensor_gain": "the sensor's gain error within +-this: a number (one common "
                               "error) or one per axis (independent)",
    "uncertainty.sensor_misalignment": "the sensor's misalignment within +-this (each "
                                       "angle), at most pi/2",
    "uncertainty.sensor_bias": "the sensor's bias within +-this on each axis, independently",
    "uncertainty.pd_gain": "the plant's PD gains (P and D together) within +-this share",
    "uncertainty.delay": "implementation.delay within +-this many samples (>= 0); needs "
                         "[implementation]",
    "nullspace.stiffness": "K_n of the posture task of a redundant arm (default M(q0))",
    "requirements.max_response_error": "response_fidelity: step response against (19)",
    "requirements.min_decay_ratio": "decay_rate: slowest mode against the desired slowest",
    "requirements.max_stiffness_error": "stiffness_error (off unless set)",
    "requirements.max_drift": "drift: steady-state offset of the [plant] (off unless set)",
    "requirements.min_sample_time_margin": "largest stable T / T - 1 (needs [implementation])",
    "requirements.min_delay_margin": "largest stable delay - delay (needs [implementation])",
    "requirements.min_environment_stiffness": "environment_stiffness_margin must reach it",
    "requirements.thin_margin": "a passing check with less slack than this warns "
                                "(thin_<check>; docs/guide/checks-and-verdicts.md)",
    "requirements.joint_limit_margin": "joint_limits warns when the loaded equilibrium is "
                                        "nearer a limit than this share of the joint's range "
                                        "(default 0.05)",
    "requirements.min_contact_stiffness": "body_contacts: the softest contact spring every "
                                          "body point must withstand (a braced human arm)",
    "requirements.contacts": '"warn": body_contacts warns; "required": the failing check '
                             'contact_stiffness_margin; "off": no body scan',
    "requirements.strict": "warn exits 1 as fail does (as --strict)",
    "environment.kind": '"spring" (default, bilateral) or "wall" (unilateral)',
    "environment.stiffness": "a number (every translation), one per wrench axis or a matrix "
                             "in base axes; a wall: a number",
    "environment.damping": "the same shapes as stiffness",
    "environment.mass": "rigidly attached at the point (analysis only)",
    "environment.normal": "a wall's normal, toward the robot (default: against the load)",
    "environment.position": "a point on the wall (default: the point's rest position)",
}

SECTIONS = {
    "robot": "The robot model (the controller's model).",
    "impedance": "The desired impedance (11) / (19).",
    "position_controller": "The joint PD (7) / (25).",
    "admittance": "The admittance law.",
    "load": "The external load: the equilibrium's load and the simulated step.",
    "implementation": "The controller as it runs: a sampled-data admittance "
                      "([Sampled implementations](../guide/sampled-implementations.md)).",
    "plant": "The robot as it is, where it differs from the controller's model.",
    "sensor": "A compliant sensor (the base on a spring-damper per wrench axis) and its "
              "calibration ([Robustness](../guide/robustness.md)).",
    "uncertainty": "Ranges around the nominal plant and sensor: the robust checks "
                   "([Robustness](../guide/robustness.md)).",
    "nullspace": "The posture task of a redundant arm's set-point map "
                 "([Case files](../guide/case-files.md#redundant-arms-n--m-the-null-space-task)).",
    "requirements": "What PASS means ([Checks and verdicts]"
                    "(../guide/checks-and-verdicts.md#requirements-what-pass-means-requirements-every-kind)).",
    "environment": "A spring-damper(-mass) or a wall at the load's point "
                   "([Contacts](../guide/contacts.md#the-environment-environment)).",
}


def _g(value: float) -> str:
    """A number as a person writes it: 0.25, 9.81, 1e12, 1e-12."""
    text = f"{value:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def _number_range(field: Number) -> str:
    top = _g(field.maximum)
    if field.minimum is None:
        return f"|x| <= {top}"
    if field.strict and field.minimum == 0.0:
        return f"{_g(TINY)} to {top}"  # positive: at least TINY (schema.Number.validate)
    relation = ">" if field.strict else ">="
    if field.minimum == 0.0 and not field.strict:
        return f"0 to {top}"
    return f"{relation} {_g(field.minimum)}, at most {top}"


def _vector_range(field: Vector) -> str:
    top = _g(field.maximum)
    if field.positive:
        return f"each {_g(TINY)} to {top}"
    if field.nonnegative:
        return f"each 0 to {top}"
    return f"each |x| <= {top}"


def _integer_range(field: Integer) -> str:
    if field.maximum is not None:
        return f"{field.minimum} to {field.maximum}"
    return f">= {field.minimum}"


def describe(field) -> tuple[str, str]:
    """(type, allowed range) of a schema field object; unknown field types are named."""
    if isinstance(field, Number):
        return "number", _number_range(field)
    if isinstance(field, Vector):
        return "list of numbers", _vector_range(field)
    if isinstance(field, Matrix):
        return ("matrix: list of diagonal entries or list of rows",
                f"symmetric positive definite, smallest eigenvalue >= {_g(TINY)}")
    if isinstance(field, Stiffness):
        return ("number, list of diagonal entries or list of rows",
                "number >= 0; matrix symmetric positive semidefinite")
    if isinstance(field, Choice):
        return "string", "one of " + ", ".join(f'"{c}"' for c in field.choices)
    if isinstance(field, Integer):
        return "whole number", _integer_range(field)
    if isinstance(field, Boolean):
        return "boolean", "true or false"
    if isinstance(field, Text):
        return "string", "any"
    if isinstance(field, NumberOrVector):
        low = "0" if field.nonnegative else f"-{_g(field.maximum)}"
        return "number or list of numbers", f"each {low} to {_g(field.maximum)}"
    if isinstance(field, Points):
        return "list of points (lists of numbers)", "finite numbers"
    if isinstance(field, NumberTable):
        return "table of names to numbers", "finite numbers"
    if isinstance(field, ArgumentTable):
        return "table of names to strings, numbers or booleans", "any"
    return type(field).__name__, NONE


def _default(field) -> str:
    if getattr(field, "required", False):
        return "required"
    default = getattr(field, "default", None)
    if default is None:
        return NONE
    if isinstance(default, tuple):
        return "[" + ", ".join(_g(v) for v in default) + "]"
    if isinstance(default, bool):
        return "true" if default else "false"
    if isinstance(default, str):
        return f'"{default}"'
    if isinstance(default, float):
        return _g(default)
    return str(default)


def _cell(text: str) -> str:
    """A table cell: a vertical bar in the text would end the cell."""
    return (text or NONE).replace("|", "\\|")


def _unit(field) -> str:
    unit = getattr(field, "unit", "")
    return unit.replace("|", "or") if unit else NONE


def _row(dotted: str, field) -> str:
    kind, allowed = describe(field)
    cells = [f"`{dotted}`", kind, _unit(field), _cell(_default(field)), _cell(allowed),
             _cell(SYMBOLS.get(dotted, NONE)), _cell(MEANINGS.get(dotted, NONE))]
    return "| " + " | ".join(cells) + " |"


HEADER = ("| key | type | unit | default | allowed | paper | meaning |\n"
          "|---|---|---|---|---|---|---|")


def _kind_section(kind: str, schema: dict) -> list[str]:
    lines = [f"## Kind `{kind}`", ""]
    lines += [f"Sections: {', '.join(f'`[{s}]`' for s in schema)}, and `[[sweeps]]`, "
              "`[sources]` (below).", ""]
    for section, fields in schema.items():
        lines += [f"### `{kind}`: `[{section}]`", ""]
        if section in SECTIONS:
            lines += [SECTIONS[section], ""]
        lines += [HEADER]
        lines += [_row(f"{section}.{key}", field) for key, field in fields.items()]
        lines += [""]
    return lines


def case_keys_markdown(schemas: dict | None = None) -> str:
    """The Markdown of docs/reference/case-keys.md, from ``schemas`` (default: the schema's
    SCHEMAS, read when called), TOP_LEVEL and SWEEP_KEYS."""
    schemas = SCHEMAS if schemas is None else schemas
    lines = [
        "# Case keys",
        "",
        "<!-- Generated from the schema; do not edit by hand. Regenerate with:",
        f"     {REGENERATE}",
        "     (a test fails when this file is stale). -->",
        "",
        "Every key a case file may hold, per kind and section, generated from the schema: its",
        "type, unit, default (\"required\" where the case must give it, \"—\" where it is "
        "optional",
        "and off or derived when absent), the range the schema allows, and the paper's symbol",
        "with its equations. Sizes (one entry per joint, per task coordinate or per wrench",
        "axis) are checked when the case is built, and named in the error. Every number of a",
        f"case is at most {_g(MAGNITUDE)} in magnitude, and a positive one at least {_g(TINY)}.",
        f"Regenerate this file with `{REGENERATE}`; see",
        "[Case files](../guide/case-files.md#the-case-key-reference-and-regenerating-it).",
        "",
        "Kinds: " + ", ".join(f"[`{k}`](#kind-{k.replace(' ', '-')})" for k in schemas) + ".",
        "",
        "## Top level",
        "",
        HEADER,
    ]
    lines += [_row(key, field) for key, field in TOP_LEVEL.items()]
    lines += [""]
    for kind, schema in schemas.items():
        lines += _kind_section(kind, schema)
    lines += [
        "## `[[sweeps]]` (every kind)",
        "",
        "Feasibility maps added to the case's report ([Sweeps](../guide/sweeps.md)); an array "
        "of tables, each with:",
        "",
        "| key | expected |",
        "|---|---|",
    ]
    lines += [f"| `sweeps[].{key}` | {_cell(text)} |" for key, text in SWEEP_KEYS.items()]
    lines += [
        "",
        "## `[sources]` (every kind)",
        "",
        "Where a value comes from, shown in the report's parameter table: a table of strings "
        "keyed by any dotted key of the kind's schema, e.g. `\"impedance.inertia\" = "
        "\"paper, Table III\"`.",
        "",
    ]
    return "\n".join(lines)


def repository_root(start: Path | None = None) -> Path:
    """The folder holding pyproject.toml, upward from ``start`` (this file), else the
    current folder."""
    here = (start or Path(__file__)).resolve()
    for folder in [here, *here.parents]:
        if (folder / "pyproject.toml").is_file():
            return folder
    return Path.cwd()


def main(argv: list[str] | None = None) -> Path:
    """Write docs/reference/case-keys.md under the repository root (argv[0], if given)."""
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0]) if argv else repository_root()
    target = root / OUTPUT
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(case_keys_markdown(), encoding="utf-8")
    print(f"wrote {target}")
    return target


if __name__ == "__main__":
    main()
