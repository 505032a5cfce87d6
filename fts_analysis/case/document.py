"""Case files: load a TOML design or a built-in preset, apply ``--set`` overrides, validate.

Flow: path or preset name -> raw document -> overrides -> schema check -> frozen ``Case``.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from fts_analysis.errors import CaseError, clip
from fts_analysis.case.limits import MAX_PD_STEPS, MAX_SAMPLE_TIME, check_samples, count
from fts_analysis.models.base import Contact
from fts_analysis.case.schema import validate_document


@dataclass(frozen=True)
class Impedance:
    """Desired impedance (11)/(19): inertia M_d, damping D_d, stiffness K_d.

    Floats for the 1-DOF case, (m, m) arrays for Cartesian ones.
    """

    inertia: float | np.ndarray
    damping: float | np.ndarray
    stiffness: float | np.ndarray


@dataclass(frozen=True)
class PositionController:
    """PD position controller (7): stiffness gain P and damping gain D."""

    p: float
    d: float


@dataclass(frozen=True)
class Load:
    """A constant external force F_ext, applied as a step at ``step_time`` for ``duration``."""

    force: float
    step_time: float
    duration: float


@dataclass(frozen=True)
class Implementation:
    """The controller as it runs: the admittance every ``sample_time`` [s], F_b through an
    optional low-pass (``filter_cutoff`` [Hz], ``filter_order`` first-order sections) and a
    transport delay of ``delay`` samples. The joint PD is continuous, or sampled with its
    torque held every ``pd_sample_time`` (a whole fraction of ``sample_time``)."""

    sample_time: float
    filter_cutoff: float | None = None
    filter_order: int = 1
    delay: int = 0
    pd_sample_time: float | None = None  # None: the joint PD is continuous

    @property
    def pd_steps(self) -> int:
        """PD updates per admittance period (1 with a continuous PD: one exact step)."""
        if self.pd_sample_time is None:
            return 1
        return int(round(self.sample_time / self.pd_sample_time))


def implementation_of(doc: dict) -> Implementation | None:
    """The [implementation] of a validated document, None where the controller is continuous."""
    section = doc.get("implementation") or {}
    if "sample_time" not in section:
        if section:
            raise CaseError("case key 'implementation.sample_time' is missing; it is required "
                            "when [implementation] sets a filter or a delay")
        return None
    order = section.get("filter_order", 1)
    if order not in (1, 2):
        raise CaseError(f"case key 'implementation.filter_order' = {order}: expected 1 or 2")
    if section["sample_time"] > MAX_SAMPLE_TIME:
        raise CaseError(f"case key 'implementation.sample_time' = {section['sample_time']:g} s:"
                        f" expected at most {MAX_SAMPLE_TIME:g} s (a controller period; the "
                        "sampled analysis searches its margin up to there)")
    pd_period = section.get("pd_sample_time")
    if pd_period is not None:
        ratio = section["sample_time"] / pd_period
        if ratio > MAX_PD_STEPS * (1 + 1e-9):
            raise CaseError(f"case key 'implementation.pd_sample_time' = {pd_period:g} s gives "
                            f"{count(ratio)} PD steps per admittance period (sample_time "
                            f"{section['sample_time']:g} s); the limit is {MAX_PD_STEPS}")
        if pd_period > section["sample_time"] or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise CaseError(f"case key 'implementation.pd_sample_time' = {pd_period:g}: "
                            f"expected sample_time ({section['sample_time']:g} s) divided by a "
                            "whole number")
    return Implementation(section["sample_time"], section.get("filter_cutoff"), order,
                          section.get("delay", 0), pd_period)


@dataclass(frozen=True)
class OneDofCase:
    """The 1-DOF design of Section III: a mass M on a base force sensor."""

    name: str
    mass: float
    impedance: Impedance
    controller: PositionController
    variant: str
    load: Load
    document: dict = field(repr=False, compare=False)  # resolved, as ``show`` prints it
    implementation: Implementation | None = None

    kind = "one-dof"
    axes = ("x",)


@dataclass(frozen=True)
class PlanarRobot:
    """The planar arm of a case: link lengths [m], masses [kg], inertias [kg m^2], q0 [rad]."""

    link_lengths: tuple[float, ...]
    link_masses: tuple[float, ...]
    link_inertias: tuple[float, ...]
    gravity: float
    q0: np.ndarray
    elbow: str


@dataclass(frozen=True)
class JointController:
    """Joint PD (25): P (n, n), and D (n, n) or a damping ratio for double diagonalization."""

    p: np.ndarray
    d: np.ndarray | None
    damping_ratio: float | None


@dataclass(frozen=True)
class CartesianLoad:
    """A constant wrench (f_x, f_y, m_z) at the tip or at ``contact``, stepped at ``step_time``."""

    force: np.ndarray
    contact: Contact | None
    step_time: float
    duration: float


@dataclass(frozen=True)
class CartesianCase:
    """A Cartesian design: the fields every non-1-DOF kind shares; ``robot`` is per kind."""

    name: str
    robot: object
    impedance: Impedance
    controller: JointController
    variant: str
    solver: str
    load: CartesianLoad
    document: dict = field(repr=False, compare=False)
    implementation: Implementation | None = None
    nullspace_stiffness: np.ndarray | None = None  # K_n (n, n) of a redundant arm, or None


@dataclass(frozen=True)
class PlanarCase(CartesianCase):
    """A Cartesian design on the planar arm (Section V); ``robot`` is a PlanarRobot."""

    kind = "planar"
    axes = ("x", "y", "phi")


@dataclass(frozen=True)
class UrdfRobot:
    """A URDF robot: file (absolute path), frames by name, q0 [rad], task, gravity [m/s^2]."""

    urdf: str
    base_link: str
    end_effector: str
    sensor_frame: str | None
    q0: np.ndarray
    task: str
    gravity: tuple
    locked_joints: dict = field(default_factory=dict)  # {joint: value [rad, m]}, fixed


@dataclass(frozen=True)
class UrdfCase(CartesianCase):
    """A Cartesian design on a robot from a URDF file; ``robot`` is a UrdfRobot."""

    kind = "urdf"

    @property
    def axes(self) -> tuple[str, ...]:
        return task_axes_of(self.document)


Case = OneDofCase | PlanarCase | UrdfCase

SPATIAL_TASK = ("x", "y", "z", "rx", "ry", "rz")


def task_axes_of(doc: dict) -> tuple[str, ...]:
    """Names of the task coordinates of a validated case document."""
    if doc["kind"] == "one-dof":
        return ("x",)
    if doc["kind"] == "urdf" and doc["robot"]["task"] == "spatial":
        return SPATIAL_TASK
    return PLANAR_TASK


def preset_names() -> list[str]:
    """Names of the built-in presets, sorted."""
    files = resources.files("fts_analysis.case.presets").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def preset_description(name: str) -> str:
    """The ``name`` key of a preset: a one-line description."""
    return _read_preset(name).get("name", "")


def _read_preset(name: str) -> dict:
    text = resources.files("fts_analysis.case.presets").joinpath(f"{name}.toml").read_text()
    return tomllib.loads(text)


MAX_CASE_BYTES = 1_000_000  # a case file is a few kB; more is not a case (e.g. a disk image)
MAX_NESTING = 8  # tables and arrays inside each other; a matrix is 2, [[sweeps]] 3


def read_document(source: str) -> dict:
    """The raw TOML document of a case file path or a preset name."""
    path = Path(source)
    try:
        is_file, is_dir = path.is_file(), path.is_dir()
    except (OSError, ValueError) as err:  # a name too long, an embedded NUL, no permission
        raise CaseError(f"case '{clip(source)}': cannot be used as a path "
                        f"({getattr(err, 'strerror', None) or err})", key="case") from None
    if is_dir:
        raise CaseError(f"case '{source}' is a directory; expected a TOML case file or a "
                        f"preset ({', '.join(preset_names())})", key="case")
    if is_file:
        return _resolve_urdf(_parse_case_file(path, source), path.resolve().parent)
    if source in preset_names():
        return _resolve_urdf(_read_preset(source),
                             Path(str(resources.files("fts_analysis.case.presets"))))
    raise CaseError(
        f"case '{clip(source)}': no such file, and not a preset (presets: "
        f"{', '.join(preset_names())})", key="case")


def _parse_case_file(path: Path, source: str) -> dict:
    where = f"case file '{source}'"
    try:
        size = path.stat().st_size
        if size > MAX_CASE_BYTES:
            raise CaseError(f"{where}: {size} bytes; a case file may have at most "
                            f"{MAX_CASE_BYTES} bytes", key=source)
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise CaseError(f"{where}: not UTF-8 text ({err.reason} at byte {err.start}); expected "
                        "a TOML case file", key=source) from None
    except OSError as err:
        raise CaseError(f"{where}: cannot be read ({err.strerror or err})", key=source) from None
    doc = _parse_toml(text, where)
    _check_nesting(doc, where)
    return doc


def _parse_toml(text: str, where: str) -> dict:
    """tomllib.loads with its failures as CaseError (deep nesting, integers past the limit)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{where}: not valid TOML ({err})") from None
    except RecursionError:
        raise CaseError(f"{where}: values nested too deeply; at most {MAX_NESTING} levels "
                        "of arrays and tables") from None
    except ValueError as err:  # e.g. an integer of more than 4300 digits
        raise CaseError(f"{where}: a value cannot be read ({err})") from None


def _check_nesting(value, where: str) -> None:
    """CaseError where arrays and tables nest deeper than MAX_NESTING (iterative: no recursion)."""
    stack = [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if depth > MAX_NESTING:
            raise CaseError(f"{where}: values nested more than {MAX_NESTING} levels deep "
                            "(arrays and tables); a case needs at most 3")
        children = item.values() if isinstance(item, dict) else item if isinstance(
            item, list) else ()
        stack.extend((child, depth + 1) for child in children)


def _resolve_urdf(doc: dict, folder: Path) -> dict:
    """A relative ``robot.urdf`` is relative to the case file's folder; make it absolute."""
    robot = doc.get("robot")
    if doc.get("kind") == "urdf" and isinstance(robot, dict) and isinstance(robot.get("urdf"), str):
        if "://" not in robot["urdf"] and not Path(robot["urdf"]).is_absolute():
            robot["urdf"] = str(folder / robot["urdf"])
    return doc


def parse_override(text: str) -> tuple[list[str], object]:
    """Split ``section.key=value``; the value is read as TOML, else kept as a plain string."""
    if "=" not in text:
        raise CaseError(f"--set '{clip(text)}': expected section.key=value", key="--set")
    dotted, raw = (part.strip() for part in text.split("=", 1))
    path = dotted.split(".")
    if not dotted or any(not part for part in path) or len(path) > 2:
        raise CaseError(f"--set '{clip(text)}': expected a key of the form section.key "
                        "or key", key="--set")
    where = f"--set '{clip(text)}'"
    if "\n" in raw or "\r" in raw:
        raise CaseError(f"{where}: the value must be on one line", key=dotted)
    try:
        value = _parse_toml(f"v = {raw}", where)["v"]
    except CaseError as err:
        if "not valid TOML" not in str(err):
            raise CaseError(str(err), key=dotted) from None
        value = raw
    try:
        _check_nesting(value, where)
    except CaseError as err:
        raise CaseError(str(err), key=dotted) from None
    return path, value


OVERRIDE_SOURCE = "override (--set)"


def apply_overrides(doc: dict, overrides: list[str]) -> dict:
    """A copy of ``doc`` with every ``section.key=value`` override applied in order."""
    doc = copy.deepcopy(doc)
    for text in overrides:
        path, value = parse_override(text)
        if len(path) == 1:
            doc[path[0]] = value
            continue
        section = doc.setdefault(path[0], {})
        if not isinstance(section, dict):
            raise CaseError(f"--set '{text}': '{path[0]}' is not a section")
        section[path[1]] = value
        if path[0] != "sources":  # where the value now comes from, for show and the report
            sources = doc.setdefault("sources", {})
            if isinstance(sources, dict):
                sources[".".join(path)] = OVERRIDE_SOURCE
    return doc


def load_case(source: str, overrides: list[str] | tuple[str, ...] = ()) -> Case:
    """Load, override and validate a case; the single entry point for every command."""
    doc = validate_document(apply_overrides(read_document(source), list(overrides)))
    return build_case(doc)


def build_case(doc: dict) -> Case:
    """The typed case of a validated document."""
    _check_load_window(doc)
    if doc["kind"] == "planar":
        case = _planar_case(doc)
    elif doc["kind"] == "urdf":
        case = _urdf_case(doc)
    else:
        case = _one_dof_case(doc)
    return case


SIMULATION_PERIOD = 1e-3  # [s] the output period of the continuous simulation


def simulation_samples(case: Case) -> int:
    """Samples a simulation of ``case`` stores; ResourceError past the limits (limits.py).
    Checked before a simulation starts (``simulate``, ``report``), not for an analysis."""
    joints = 1 if case.kind == "one-dof" else len(case.robot.q0)
    period = case.implementation.sample_time if case.implementation else SIMULATION_PERIOD
    return check_samples(case.load.duration, period, joints, len(case.axes))


def _check_load_window(doc: dict) -> None:
    """The load step must act: ``step_time`` before the end of the run."""
    load = doc["load"]
    if load["step_time"] >= load["duration"]:
        raise CaseError(f"case key 'load.step_time' = {load['step_time']:g} s: expected less "
                        f"than load.duration = {load['duration']:g} s (the load would never "
                        "act)", key="load.step_time")


PLANAR_TASK = ("x", "y", "phi")


def _sized(doc: dict, section: str, key: str, size: int, what: str) -> np.ndarray:
    value = np.array(doc[section][key], dtype=float)
    if value.shape[0] != size:
        raise CaseError(f"case key '{section}.{key}' is {value.shape[0]}x{value.shape[0]}; "
                        f"expected {size}x{size} ({what})" if value.ndim == 2 else
                        f"case key '{section}.{key}' has {value.shape[0]} entries; "
                        f"expected {size} ({what})")
    return value


def _planar_case(doc: dict) -> PlanarCase:
    robot = doc["robot"]
    n = len(robot["link_lengths"])
    if n < len(PLANAR_TASK):
        raise CaseError(f"case key 'robot.link_lengths' has {n} entries; the planar task "
                        "(x, y, phi) needs at least 3 joints (3: the paper's case; more: "
                        "redundant, with the [nullspace] posture task)")
    masses = _sized(doc, "robot", "link_masses", n, "one per link")
    inertias = (_sized(doc, "robot", "link_inertias", n, "one per link")
                if "link_inertias" in robot else np.zeros(n))
    q0 = _sized(doc, "robot", "q0", n, "one angle per joint")
    elbow = robot.get("elbow", "up" if q0[1] <= 0 else "down")
    if (elbow == "up") != (q0[1] <= 0):
        raise CaseError(f"case key 'robot.elbow' = {elbow!r} does not match q0: q0[1] = "
                        f"{q0[1]:g} rad is on the \"{'up' if q0[1] <= 0 else 'down'}\" branch")
    load = doc["load"]
    contact = None
    if ("contact_link" in load) != ("contact_distance" in load):
        raise CaseError("case keys 'load.contact_link' and 'load.contact_distance' go together")
    if "contact_link" in load:
        link, distance = load["contact_link"], load["contact_distance"]
        if link > n:
            raise CaseError(f"case key 'load.contact_link' = {link}: expected 1 to {n}")
        if distance > robot["link_lengths"][link - 1]:
            raise CaseError(f"case key 'load.contact_distance' = {distance:g}: expected 0 to "
                            f"{robot['link_lengths'][link - 1]:g} m (link {link}'s length)")
        contact = Contact(link, distance)
    return PlanarCase(
        robot=PlanarRobot(tuple(robot["link_lengths"]), tuple(masses.tolist()),
                          tuple(inertias.tolist()),
                          robot["gravity"], q0, elbow),
        load=CartesianLoad(_sized(doc, "load", "force", 3, "f_x, f_y, m_z"), contact,
                           load["step_time"], load["duration"]),
        **_cartesian_parts(doc, PLANAR_TASK, n),
    )


def _cartesian_parts(doc: dict, axes: tuple[str, ...], joints: int) -> dict:
    """The fields every Cartesian case shares: impedance (task-sized), joint controller and
    [nullspace] (joint-sized), admittance, [implementation]."""
    task = len(axes)
    pc = doc["position_controller"]
    d = _sized(doc, "position_controller", "d", joints, "joints") if "d" in pc else None
    if d is None and "damping_ratio" not in pc:
        raise CaseError("case key 'position_controller.d' is missing; give d or damping_ratio")
    return {
        "name": doc["name"],
        "impedance": Impedance(*(_sized(doc, "impedance", k, task, f"task ({', '.join(axes)})")
                                 for k in ("inertia", "damping", "stiffness"))),
        "controller": JointController(_sized(doc, "position_controller", "p", joints, "joints"),
                                      d, pc.get("damping_ratio")),
        "nullspace_stiffness": _nullspace_stiffness(doc, task, joints),
        "variant": doc["admittance"]["variant"],
        "solver": doc["admittance"]["solver"],
        "document": doc,
        "implementation": implementation_of(doc),
    }


def _nullspace_stiffness(doc: dict, task: int, joints: int) -> np.ndarray | None:
    """K_n of [nullspace] (n, n), None for M(q0); refused on an arm that is not redundant."""
    section = doc.get("nullspace") or {}
    if "stiffness" not in section:
        return None
    if joints <= task:
        raise CaseError(f"case key 'nullspace.stiffness': the arm has {joints} joints for a "
                        f"{task}-coordinate task, so it has no null space; remove [nullspace]")
    return _sized(doc, "nullspace", "stiffness", joints, "joints")


def _one_dof_case(doc: dict) -> OneDofCase:
    mass = doc["robot"]["mass"]
    pc = doc["position_controller"]
    if "d" in pc:
        d = pc["d"]
    elif "damping_ratio" in pc:
        d = 2.0 * pc["damping_ratio"] * math.sqrt(pc["p"] * mass)
    else:
        raise CaseError(
            "case key 'position_controller.d' is missing; give d or damping_ratio"
        )
    imp = doc["impedance"]
    load = doc["load"]
    return OneDofCase(
        name=doc["name"],
        mass=mass,
        impedance=Impedance(imp["inertia"], imp["damping"], imp["stiffness"]),
        controller=PositionController(pc["p"], d),
        variant=doc["admittance"]["variant"],
        load=Load(load["force"], load["step_time"], load["duration"]),
        document=doc,
        implementation=implementation_of(doc),
    )


def _urdf_case(doc: dict) -> UrdfCase:
    from fts_analysis.models.urdf_arm import FrameContact

    robot, load = doc["robot"], doc["load"]
    axes = task_axes_of(doc)
    task = len(axes)
    gravity = _sized(doc, "robot", "gravity", 3, "a vector in the base frame")
    force = (_sized(doc, "load", "force", task, ", ".join(f"F_{a}" for a in axes))
             if "force" in load else np.zeros(task))
    if "contact_point" in load and "contact_frame" not in load:
        raise CaseError("case key 'load.contact_point' needs 'load.contact_frame'")
    contact = None
    if "contact_frame" in load:
        point = (_sized(doc, "load", "contact_point", 3, "a point in the contact frame [m]")
                 if "contact_point" in load else np.zeros(3))
        contact = FrameContact(load["contact_frame"], tuple(point.tolist()))
    return UrdfCase(
        robot=UrdfRobot(robot["urdf"], robot["base_link"], robot["end_effector"],
                        robot.get("sensor_frame"),
                        np.array(robot["q0"], dtype=float), robot["task"],
                        tuple(gravity.tolist()), dict(robot.get("locked_joints", {}))),
        load=CartesianLoad(force, contact, load["step_time"], load["duration"]),
        **_cartesian_parts(doc, axes, len(robot["q0"])),
    )
