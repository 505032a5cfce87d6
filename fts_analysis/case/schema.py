"""What a case file may contain: every section, key, type and allowed range, per case kind.

Keys may be added here later, never renamed: users' case files and CI scripts depend on them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fts_analysis.case.limits import MAX_DELAY
from fts_analysis.errors import CaseError, given, shown

# Every number of a case is at most MAGNITUDE in size, and every positive one at least TINY:
# beyond these the closed loop's matrices overflow (1e-308 kg gives 1/M = inf) or lose every
# digit, and no robot is designed there (see README, "Limits").
MAGNITUDE = 1e12
TINY = 1e-12
PSD_TOLERANCE = 1e-4  # a stiffness matrix's eigenvalues may dip this far below 0, relative to
# its norm: entries rounded to 4 significant digits move them by up to about 1e-4 of it (a
# rank-one spring [[179.9, 60.18], [60.18, 20.13]]: -6.1e-6 of its norm)
MAX_ANGLE = 100.0  # [rad] a joint angle of q0 (16 turns); beyond, sin and cos lose digits


@dataclass(frozen=True)
class Number:
    """A real number; ``minimum`` is exclusive when ``strict`` (``positive`` means > 0)."""

    required: bool = True
    default: float | None = None
    minimum: float | None = None
    strict: bool = True
    unit: str = ""
    maximum: float = MAGNITUDE  # |value|

    def validate(self, key: str, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a number")
        try:
            value = float(value)
        except OverflowError:  # a whole number beyond every float
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a finite number of "
                            f"magnitude at most {MAGNITUDE:g}") from None
        if not math.isfinite(value):
            raise CaseError(f"case key '{key}' = {value}: expected a finite number")
        if abs(value) > self.maximum:
            raise CaseError(f"case key '{key}' = {given(value)}: expected a magnitude of at most "
                            f"{self.maximum:g}{' ' + self.unit if self.unit else ''}")
        if self.minimum is not None:
            below = value <= self.minimum if self.strict else value < self.minimum
            if below:
                relation = ">" if self.strict else ">="
                raise CaseError(
                    f"case key '{key}' = {given(value)}: must be {relation} {self.minimum:g}"
                )
            if self.strict and self.minimum == 0.0 and value < TINY:
                raise CaseError(f"case key '{key}' = {given(value)}: expected a positive number of "
                                f"at least {TINY:g}{' ' + self.unit if self.unit else ''} "
                                "(smaller values overflow the loop's matrices)")
        return value


def positive(unit: str = "", required: bool = True, default: float | None = None) -> Number:
    return Number(required=required and default is None, default=default, minimum=0.0,
                  strict=True, unit=unit)


def nonnegative(unit: str = "", required: bool = True, default: float | None = None) -> Number:
    return Number(required=required and default is None, default=default, minimum=0.0,
                  strict=False, unit=unit)


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of strings."""

    choices: tuple[str, ...]
    required: bool = False
    default: str | None = None

    def validate(self, key: str, value: Any) -> str:
        if value not in self.choices:
            allowed = ", ".join(f'"{c}"' for c in self.choices)
            raise CaseError(f"case key '{key}' = {shown(value)}: expected one of {allowed}")
        return value


@dataclass(frozen=True)
class Text:
    """Free text such as a case name."""

    required: bool = False
    default: str | None = None

    def validate(self, key: str, value: Any) -> str:
        if not isinstance(value, str):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a string")
        return value


@dataclass(frozen=True)
class Boolean:
    """true or false."""

    required: bool = False
    default: bool | None = None

    def validate(self, key: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected true or false")
        return value


@dataclass(frozen=True)
class Integer:
    """A whole number of at least ``minimum``."""

    required: bool = False
    default: int | None = None
    minimum: int = 1
    maximum: int | None = None
    why: str = ""  # why the maximum, for its message

    def validate(self, key: str, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a whole number")
        if value < self.minimum:
            raise CaseError(f"case key '{key}' = {shown(value)}: must be >= {self.minimum}")
        if self.maximum is not None and value > self.maximum:
            raise CaseError(f"case key '{key}' = {shown(value)}: expected {self.minimum} to "
                            f"{self.maximum}{self.why}")
        return value


def _finite_number(key: str, value: Any) -> float:
    return Number(minimum=None).validate(key, value)


@dataclass(frozen=True)
class Vector:
    """A list of finite numbers; ``positive`` / ``nonnegative`` bound every entry."""

    required: bool = True
    default: tuple | None = None
    positive: bool = False
    nonnegative: bool = False
    unit: str = ""
    maximum: float = MAGNITUDE  # |entry|

    def validate(self, key: str, value: Any) -> list[float]:
        if not isinstance(value, list) or not value:
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a list of numbers")
        entries = [Number(minimum=None, maximum=self.maximum, unit=self.unit).validate(
            f"{key}[{i}]", v) for i, v in enumerate(value)]
        for i, v in enumerate(entries):
            if self.positive and v <= 0:
                raise CaseError(f"case key '{key}[{i}]' = {given(v)}: must be > 0")
            if self.positive and v < TINY:
                raise CaseError(f"case key '{key}[{i}]' = {given(v)}: expected at least {TINY:g}"
                                f"{' ' + self.unit if self.unit else ''} (smaller values "
                                "overflow the loop's matrices)")
            if self.nonnegative and v < 0:
                raise CaseError(f"case key '{key}[{i}]' = {given(v)}: must be >= 0")
        return entries


@dataclass(frozen=True)
class NumberOrVector:
    """One number or a list of numbers, each of magnitude at most ``maximum`` (the size is
    checked where the robot's task is known); ``nonnegative`` bounds them below by 0."""

    required: bool = False
    default: float | None = None
    unit: str = ""
    maximum: float = MAGNITUDE
    nonnegative: bool = False

    def validate(self, key: str, value: Any):
        if isinstance(value, list):
            return [self.validate(f"{key}[{i}]", v) for i, v in enumerate(value)] or \
                Vector().validate(key, value)
        number = Number(minimum=None, maximum=MAGNITUDE, unit=self.unit).validate(key, value)
        if abs(number) > self.maximum or (self.nonnegative and number < 0):
            allowed = (f"0 to {self.maximum:g}" if self.nonnegative else
                       f"-{self.maximum:g} to {self.maximum:g}")
            raise CaseError(f"case key '{key}' = {given(number)}: expected {allowed}"
                            f"{f' ({self.unit})' if self.unit else ''}", key=key.split("[")[0])
        return number


@dataclass(frozen=True)
class Points:
    """A list of points, each a list of finite numbers: plant.com = [[x, y], ...] (the sizes
    are checked where the robot is known)."""

    required: bool = False
    default: tuple | None = None
    unit: str = ""

    def validate(self, key: str, value: Any) -> list[list[float]]:
        if not isinstance(value, list) or not value or not all(isinstance(p, list) for p in value):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a list of points, "
                            "one [x, y] (planar) or [x, y, z] (urdf) per link")
        return [Vector(unit=self.unit).validate(f"{key}[{i}]", p) for i, p in enumerate(value)]


@dataclass(frozen=True)
class Matrix:
    """A symmetric positive definite matrix, given as its diagonal or as a list of rows.

    Returns the full matrix as a list of rows; the size is checked where it is known.
    """

    required: bool = True
    default: tuple | None = None
    unit: str = ""

    def validate(self, key: str, value: Any) -> list[list[float]]:
        rows = self.validate_rows(key, value)
        _require_spd(key, rows)
        return rows

    def validate_rows(self, key: str, value: Any) -> list[list[float]]:
        """The square matrix of a diagonal list or a list of rows (not yet checked SPD)."""
        if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
            rows = [[_finite_number(f"{key}[{i}][{j}]", v) for j, v in enumerate(r)]
                    for i, r in enumerate(value)]
            size = len(rows)
            if any(len(r) != size for r in rows):
                shape = "x".join(str(len(r)) for r in rows)
                raise CaseError(f"case key '{key}': rows of lengths {shape}; expected a square "
                                f"{size}x{size} matrix or a list of diagonal entries")
        elif isinstance(value, list) and value:
            diag = [_finite_number(f"{key}[{i}]", v) for i, v in enumerate(value)]
            rows = [[d if i == j else 0.0 for j in range(len(diag))] for i, d in enumerate(diag)]
        else:
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a list of diagonal "
                            "entries or a list of rows")
        return rows


@dataclass(frozen=True)
class Stiffness:
    """A number, a list of diagonal entries or a symmetric positive semidefinite matrix."""

    required: bool = True
    default: float | None = None
    unit: str = ""

    def validate(self, key: str, value: Any):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return Number(minimum=0.0, strict=False).validate(key, value)
        rows = Matrix().validate_rows(key, value)
        a = np.array(rows)
        if np.abs(a - a.T).max() > 1e-12 * max(np.abs(a).max(), 1e-300):
            raise CaseError(f"case key '{key}': the matrix is not symmetric")
        smallest, scale = float(np.linalg.eigvalsh(a)[0]), float(np.linalg.norm(a, 2))
        if smallest < -PSD_TOLERANCE * max(scale, 1e-300):
            raise CaseError(f"case key '{key}' = {shown(value)}: must be positive semidefinite: "
                            f"smallest eigenvalue {smallest:.6g}, below -{PSD_TOLERANCE:g} of "
                            f"the matrix's norm {scale:.6g}")
        return rows if isinstance(value[0], list) else [rows[i][i] for i in range(len(rows))]


def _require_spd(key: str, rows: list[list[float]]) -> None:
    a = np.array(rows)
    scale = max(np.abs(a).max(), 1e-300)
    if np.abs(a - a.T).max() > 1e-12 * scale:
        raise CaseError(f"case key '{key}': the matrix is not symmetric")
    smallest = float(np.linalg.eigvalsh(a)[0])
    if smallest <= 0:
        raise CaseError(f"case key '{key}': must be positive definite (smallest eigenvalue "
                        f"{smallest:.6g})")
    if smallest < TINY:
        raise CaseError(f"case key '{key}': smallest eigenvalue {smallest:.6g}; expected at "
                        f"least {TINY:g} (smaller values overflow the loop's matrices)")


@dataclass(frozen=True)
class NumberTable:
    """A table of names to finite numbers, e.g. robot.locked_joints = { finger = 0.0 }."""

    required: bool = False
    default: dict | None = None
    unit: str = ""
    maximum: float = MAGNITUDE  # |value|

    def validate(self, key: str, value: Any) -> dict:
        if not isinstance(value, dict):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a table of names to "
                            "numbers, e.g. { joint_name = 0.0 }")
        return {str(k): Number(minimum=None, maximum=self.maximum, unit=self.unit).validate(
            f"{key}.{k}", v) for k, v in value.items()}


@dataclass(frozen=True)
class ArgumentTable:
    """A table of names to strings, numbers or booleans: robot.xacro_args = { name = "ur5" }."""

    required: bool = False
    default: dict | None = None
    unit: str = ""

    def validate(self, key: str, value: Any) -> dict:
        if not isinstance(value, dict):
            raise CaseError(f"case key '{key}' = {shown(value)}: expected a table of xacro "
                            "arguments, e.g. { name = \"ur5\", safety_limits = true }")
        out = {}
        for name, item in value.items():
            if isinstance(item, bool):
                out[str(name)] = "true" if item else "false"
            elif isinstance(item, (str, int, float)):
                out[str(name)] = item if isinstance(item, str) else str(item)
            else:
                raise CaseError(f"case key '{key}.{name}' = {shown(item)}: expected a string, "
                                "a number or a boolean (a xacro argument)", key=key)
        return out


KINDS = ("one-dof", "planar", "urdf")
TOP_LEVEL = {"kind": Choice(KINDS, required=True), "name": Text(default="")}

ONE_DOF = {
    "robot": {"mass": positive("kg")},
    "impedance": {
        "inertia": positive("kg"),
        "damping": positive("N s/m", required=False),
        "stiffness": positive("N/m"),
        "damping_ratio": positive(required=False),
    },
    "position_controller": {
        "p": positive("N/m"),
        "d": positive("N s/m", required=False),
        "damping_ratio": positive(required=False),
    },
    "admittance": {"variant": Choice(("basic", "compensated"), default="basic")},
    "load": {
        "force": Number(required=False, default=0.0, unit="N"),
        "step_time": nonnegative("s", default=0.0),
        "duration": positive("s", default=3.0),
    },
}

PLANAR = {
    "robot": {
        "link_lengths": Vector(positive=True, unit="m"),
        "link_masses": Vector(positive=True, unit="kg"),
        "link_inertias": Vector(required=False, nonnegative=True, unit="kg m^2"),
        "gravity": nonnegative("m/s^2", default=9.81),
        "q0": Vector(unit="rad", maximum=MAX_ANGLE),
        "elbow": Choice(("up", "down")),
    },
    "impedance": {
        "inertia": Matrix(unit="kg | kg m^2"),
        "damping": Matrix(required=False, unit="N s/m | N m s/rad"),
        "stiffness": Matrix(unit="N/m | N m/rad"),
        "damping_ratio": positive(required=False),
    },
    "position_controller": {
        "p": Matrix(unit="N m/rad"),
        "d": Matrix(required=False, unit="N m s/rad"),
        "damping_ratio": positive(required=False),
    },
    "admittance": {
        "variant": Choice(("basic", "compensated"), default="basic"),
        "solver": Choice(("first-order", "exact"), default="first-order"),
    },
    "load": {
        "force": Vector(required=False, default=(0.0, 0.0, 0.0), unit="N, N, N m"),
        "contact_link": Integer(),
        "contact_distance": nonnegative("m", required=False),
        "step_time": nonnegative("s", default=0.0),
        "duration": positive("s", default=3.0),
    },
}

IMPLEMENTATION = {
    "sample_time": positive("s", required=False),
    "pd_sample_time": positive("s", required=False),
    "filter_cutoff": positive("Hz", required=False),
    "filter_order": Integer(),
    "delay": Integer(minimum=0, maximum=MAX_DELAY,
                     why=" samples (the delay line adds m states per sample to the analysed "
                         "matrices)"),
}
ONE_DOF["implementation"] = IMPLEMENTATION
PLANAR["implementation"] = IMPLEMENTATION
# [plant]: the robot as it is, where it differs from the controller's model
PD_GAIN = Number(required=False, minimum=-1.0, strict=True, maximum=1.0, unit="relative")
ONE_DOF["plant"] = {"mass": positive("kg", required=False),
                    "payload": nonnegative("kg", required=False), "pd_gain": PD_GAIN}
# payload_com: the payload's mass off the end-effector frame's origin, in that frame's axes
# (planar: x along the last link, y across it; spatial: x, y, z)
PAYLOAD_COM = Vector(required=False, unit="m")
# com: each moving link's centre of mass off where the model puts it, in the link's frame
COM = Points(unit="m")
PLANAR["plant"] = {"link_masses": Vector(required=False, positive=True, unit="kg"),
                   "com": COM, "payload": nonnegative("kg", required=False),
                   "payload_com": PAYLOAD_COM, "pd_gain": PD_GAIN}
# [sensor]: a compliant sensor, a spring-damper per task wrench axis carrying the base
# (stiffness, ...), and its calibration against the one the controller assumes (gain,
# misalignment, bias: loops/sensor.py); the calibration alone keeps the base rigid
SENSOR = {"stiffness": Vector(required=False, positive=True, unit="N/m | N m/rad"),
          "damping": Vector(required=False, nonnegative=True, unit="N s/m | N m s/rad"),
          "base_mass": nonnegative("kg", required=False),
          "base_inertia": nonnegative("kg m^2", required=False),
          "gain": NumberOrVector(unit="1", maximum=1.0),
          "misalignment": NumberOrVector(unit="rad", maximum=math.pi / 2),
          "bias": NumberOrVector(unit="N, N m")}
PLANAR["sensor"] = SENSOR
# [nullspace]: the posture task of a redundant arm's set-point map (loops/setpoint.py)
NULLSPACE = {"stiffness": Matrix(required=False, unit="N m/rad")}
PLANAR["nullspace"] = NULLSPACE

URDF = {
    "robot": {
        "urdf": Text(required=True),
        "base_link": Text(required=True),
        "end_effector": Text(required=True),
        "sensor_frame": Text(),
        "q0": Vector(unit="rad", maximum=MAX_ANGLE),
        "task": Choice(("spatial", "planar", "position"), default="spatial"),
        "gravity": Vector(required=False, default=(0.0, 0.0, -9.81), unit="m/s^2"),
        "locked_joints": NumberTable(unit="rad | m", maximum=MAX_ANGLE),
        "xacro_args": ArgumentTable(),
    },
    "impedance": {
        "inertia": Matrix(unit="kg | kg m^2"),
        "damping": Matrix(required=False, unit="N s/m | N m s/rad"),
        "stiffness": Matrix(unit="N/m | N m/rad"),
        "damping_ratio": positive(required=False),
    },
    "position_controller": PLANAR["position_controller"],
    "admittance": PLANAR["admittance"],
    "load": {
        "force": Vector(required=False, unit="N, N m"),
        "contact_frame": Text(),
        "contact_point": Vector(required=False, unit="m"),
        "step_time": nonnegative("s", default=0.0),
        "duration": positive("s", default=3.0),
    },
    "implementation": IMPLEMENTATION,
    "plant": {"mass_scale": positive(required=False), "com": COM,
              "payload": nonnegative("kg", required=False), "payload_com": PAYLOAD_COM,
              "pd_gain": PD_GAIN},
    "sensor": SENSOR,
    "nullspace": NULLSPACE,
}

# [uncertainty]: ranges around the nominal plant and sensor (case/uncertainty.py): each a
# half-width, relative (a share, 0 to 1) or absolute in the unit given
RELATIVE = "relative to nominal, 1 = 100 %"
UNCERTAINTY = {
    "link_masses": NumberOrVector(unit=RELATIVE, maximum=1.0, nonnegative=True),
    "masses": NumberOrVector(unit="kg", nonnegative=True),
    "com": NumberOrVector(unit="m", nonnegative=True),
    "mass_scale": Number(required=False, minimum=0.0, strict=False, maximum=1.0, unit=RELATIVE),
    "payload": nonnegative("kg", required=False),
    "payload_com": NumberOrVector(unit="m", nonnegative=True),
    "sensor_gain": NumberOrVector(unit=RELATIVE, maximum=1.0, nonnegative=True),
    "sensor_misalignment": NumberOrVector(unit="rad", maximum=math.pi / 2, nonnegative=True),
    "sensor_bias": NumberOrVector(unit="N, N m", nonnegative=True),
    "pd_gain": Number(required=False, minimum=0.0, strict=False, maximum=1.0, unit=RELATIVE),
    "delay": Integer(minimum=0, maximum=MAX_DELAY, why=" samples (needs [implementation])"),
}
ONE_DOF["uncertainty"] = {k: UNCERTAINTY[k] for k in ("mass_scale", "payload", "pd_gain", "delay")}
PLANAR["uncertainty"] = UNCERTAINTY
# masses stays in URDF's table so that case/uncertainty.py can say it is planar-only
URDF["uncertainty"] = {k: v for k, v in UNCERTAINTY.items() if k != "link_masses"}

# [requirements]: what PASS means (analysis/requirements.py); every kind, with defaults
REQUIREMENTS = {
    "max_response_error": positive(default=0.25),
    "min_decay_ratio": positive(default=0.5),
    "max_stiffness_error": positive(required=False),
    "max_drift": positive("m | rad", required=False),
    "min_sample_time_margin": nonnegative(required=False),
    "min_delay_margin": Integer(minimum=0),
    # the verdict (analysis/verdict.py): warn below thin_margin, body contacts, --strict
    "thin_margin": nonnegative(default=0.2),
    "min_contact_stiffness": nonnegative("N/m", default=1000.0),
    "contacts": Choice(("warn", "required", "off"), default="warn"),
    "strict": Boolean(default=False),
    # analysis/joint_limits.py: warn when the loaded equilibrium is nearer a joint limit than
    # this share of the joint's range (default 0.05 there, so presets resolve unchanged)
    "joint_limit_margin": Number(required=False, minimum=0.0, strict=False, maximum=1.0),
}
for _schema in (ONE_DOF, PLANAR, URDF):
    _schema["requirements"] = REQUIREMENTS

SCHEMAS = {"one-dof": ONE_DOF, "planar": PLANAR, "urdf": URDF}

# [environment]: a spring-damper(-mass) or a unilateral wall at the load's point (issue 13);
# stiffness/damping: a number, one entry per wrench axis, or a matrix in base axes
ENVIRONMENT = {"kind": Choice(("spring", "wall")),
               "stiffness": Stiffness(required=False, unit="N/m | N m/rad"),
               "damping": Stiffness(required=False, unit="N s/m | N m s/rad"),
               "mass": nonnegative("kg", required=False),
               "normal": Vector(required=False, unit="1"),
               "position": Vector(required=False, unit="m")}
for _schema in SCHEMAS.values():
    _schema["environment"] = ENVIRONMENT
    _schema.setdefault("requirements", {})["min_environment_stiffness"] = nonnegative(
        "N/m", required=False)


def _check_keys(given: dict, allowed: dict, unknown: str) -> None:
    """Raise for the first key of ``given`` not in ``allowed``; ``unknown`` formats the name."""
    for key in given:
        if key not in allowed:
            names = ", ".join(sorted(allowed))
            raise CaseError(f"unknown {unknown.format(key=key)}; allowed: {names}")


def validate_document(doc: dict) -> dict:
    """Check a raw case document against its kind's schema and fill in defaults.

    Returns a new nested dict with every value normalised (ints to floats).
    Raises CaseError naming the first offending key.
    """
    if not isinstance(doc, dict):
        raise CaseError("case document: expected a table of sections")
    kind = doc.get("kind")
    if kind is None:
        raise CaseError(f"case key 'kind' is missing; expected one of {', '.join(KINDS)}")
    TOP_LEVEL["kind"].validate("kind", kind)
    schema = SCHEMAS[kind]
    top_keys = {k for k, v in doc.items() if not isinstance(v, dict) and k != "sweeps"}
    _check_keys(dict.fromkeys(top_keys), TOP_LEVEL, "case key '{key}'")
    sections = {k: v for k, v in doc.items() if isinstance(v, dict) and k != "sources"}
    _check_keys(sections, schema, f"section [{{key}}] for kind '{kind}'")
    resolved: dict = {"kind": kind, "name": TOP_LEVEL["name"].validate("name", doc.get("name", ""))}
    for section, fields in schema.items():
        given = sections.get(section, {})
        _check_keys(given, fields, f"key '{section}.{{key}}'")
        resolved[section] = {}
        for key, field in fields.items():
            dotted = f"{section}.{key}"
            if key in given:
                resolved[section][key] = field.validate(dotted, given[key])
            elif field.required:
                raise CaseError(f"case key '{dotted}' is missing; it is required for kind '{kind}'")
            elif field.default is not None:
                default = field.default
                resolved[section][key] = list(default) if isinstance(default, tuple) else default
        if not resolved[section] and section not in sections:
            del resolved[section]  # an optional section nobody gave, e.g. [implementation]
    if "sources" in doc:
        resolved["sources"] = _validate_sources(doc["sources"], schema)
    if "sweeps" in doc:
        resolved["sweeps"] = _validate_sweeps(doc["sweeps"])
    return resolved


SWEEP_KEYS = {"grid": "a list of one or two 'section.key=start:stop:count' strings",
              "log": "a list of grid keys to space logarithmically",
              "title": "a string"}


def _validate_sweeps(sweeps) -> list:
    """[[sweeps]]: feasibility maps for the report; the grids are parsed when they run."""
    if not isinstance(sweeps, list) or not all(isinstance(s, dict) for s in sweeps):
        raise CaseError(f"case key 'sweeps' = {shown(sweeps)}: expected an array of tables "
                        "([[sweeps]] with grid = [...])")
    resolved = []
    for i, sweep in enumerate(sweeps):
        _check_keys(sweep, SWEEP_KEYS, f"key 'sweeps[{i}].{{key}}'")
        grid, log, title = sweep.get("grid"), sweep.get("log", []), sweep.get("title", "")
        if (not isinstance(grid, list) or not 1 <= len(grid) <= 2
                or not all(isinstance(g, str) for g in grid)):
            raise CaseError(f"case key 'sweeps[{i}].grid' = {shown(grid)}: expected "
                            f"{SWEEP_KEYS['grid']}")
        if not isinstance(log, list) or not all(isinstance(k, str) for k in log):
            raise CaseError(f"case key 'sweeps[{i}].log' = {shown(log)}: expected "
                            f"{SWEEP_KEYS['log']}")
        if not isinstance(title, str):
            raise CaseError(f"case key 'sweeps[{i}].title' = {shown(title)}: expected a string")
        resolved.append({"grid": list(grid), "log": list(log), "title": title})
    return resolved


def _validate_sources(sources, schema: dict) -> dict:
    """[sources]: where a value comes from ("paper, Table III", "assumption"), per dotted key."""
    if not isinstance(sources, dict):
        raise CaseError(f"case section [sources] = {shown(sources)}: expected a table of strings")
    known = {f"{section}.{key}" for section, fields in schema.items() for key in fields}
    for key, text in sources.items():
        if key not in known:
            raise CaseError(f"unknown key '{key}' in [sources]; "
                            f"allowed: {', '.join(sorted(known))}")
        if not isinstance(text, str):
            raise CaseError(f"case key 'sources.{key}' = {shown(text)}: expected a string")
    return dict(sources)


def unit_of(kind: str, dotted: str) -> str:
    """The unit a schema gives a dotted key ('' where it has none)."""
    section, key = dotted.split(".", 1)
    return getattr(SCHEMAS[kind].get(section, {}).get(key), "unit", "")
