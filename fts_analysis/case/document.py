"""Case files: load a TOML design or a built-in preset, apply ``--set`` overrides, validate.

Flow: path or preset name -> raw document -> overrides -> schema check -> frozen ``Case``.
"""

from __future__ import annotations

import copy
import math
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np

from fts_analysis.case.limits import check_samples
from fts_analysis.case.packages import package_above
from fts_analysis.case.schema import validate_document
from fts_analysis.case.sections import (
    PLANAR_TASK,
    CartesianLoad,
    Case,
    Contact,
    FrameContact,
    Impedance,
    JointController,
    Load,
    OneDofCase,
    PlanarCase,
    PlanarRobot,
    PositionController,
    UrdfCase,
    UrdfRobot,
    implementation_of,
    task_axes_of,
)
from fts_analysis.case.uncertainty import (
    check_plant,
    check_sensor_calibration,
    uncertain_parameters,
)
from fts_analysis.errors import CaseError, clip, shown
from fts_analysis.numerics.small import double_diagonalization_damping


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
        elif robot["urdf"].startswith("package://"):
            robot["urdf"] = _package_upward(robot["urdf"], folder)
    return doc


def _package_upward(uri: str, folder: Path) -> str:
    """A package:// URI of the package that holds the case file (its package.xml in the case's
    folder or a parent) as an absolute path: sweeps rebuild the case away from its file. Any
    other URI stays as it is, for models/urdf_source.py to resolve (ROS_PACKAGE_PATH, ...)."""
    package, _, rest = uri[len("package://"):].partition("/")
    found = package_above(package, folder)
    return str(found / rest) if found is not None and (found / rest).is_file() else uri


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


def apply_overrides(doc: dict, overrides: list[str], origin: str = OVERRIDE_SOURCE) -> dict:
    """A copy of ``doc`` with every ``section.key=value`` override applied in order; each
    overridden key's [sources] entry becomes ``origin``."""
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
                sources[".".join(path)] = origin
    return doc


def load_case(source: str, overrides: list[str] | tuple[str, ...] = (),
              origin: str = OVERRIDE_SOURCE) -> Case:
    """Load, override and validate a case; the single entry point for every command.
    ``origin`` is what the overridden keys' [sources] entries say (the --set of a user by
    default; the paper report names its own section)."""
    doc = validate_document(apply_overrides(read_document(source), list(overrides), origin))
    return build_case(doc)


def value_origins(source: str, overrides: list[str] | tuple[str, ...] = (),
                  origin: str = "--set") -> dict:
    """Where each key of the resolved case comes from: 'preset NAME' or 'case file PATH' for
    the keys the source states, ``origin`` for those an override sets (the last one wins),
    and nothing for the rest (the schema's defaults). Keys are 'section.key' or 'key'."""
    raw = read_document(source)
    stated = f"case file {source}" if Path(source).is_file() else f"preset {source}"
    origins = {}
    for name, value in raw.items():
        if name == "sources":
            continue
        if isinstance(value, dict):
            origins.update({f"{name}.{key}": stated for key in value})
        else:
            origins[name] = stated
    for text in overrides:
        origins[".".join(parse_override(text)[0])] = origin
    return origins


def build_case(doc: dict) -> Case:
    """The typed case of a validated document."""
    _check_load_window(doc)
    uncertain_parameters(doc)  # [uncertainty]'s list sizes against the robot, checked once
    check_sensor_calibration(doc)
    check_plant(doc)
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


def _sized(doc: dict, section: str, key: str, size: int | None, what: str) -> np.ndarray:
    value = np.array(doc[section][key], dtype=float)
    if size is not None and value.shape[0] != size:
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
    if "contact_distance" in load and "contact_link" not in load:
        raise CaseError(f"case key 'load.contact_distance' = {load['contact_distance']:g} "
                        "needs 'load.contact_link' (the link it is measured along)",
                        key="load.contact_distance")
    if "contact_link" in load:
        link = load["contact_link"]
        if link > n:
            raise CaseError(f"case key 'load.contact_link' = {link}: expected 1 to {n}")
        # without a distance: the link's far end (the next joint, or the tip)
        distance = load.get("contact_distance", robot["link_lengths"][link - 1])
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


def _cartesian_parts(doc: dict, axes: tuple[str, ...], joints: int | None) -> dict:
    """The fields every Cartesian case shares: impedance (task-sized), joint controller and
    [nullspace] (joint-sized; ``joints`` None: sized later by check_joint_sizes, once the
    URDF says how many joints the arm has), admittance, [implementation]."""
    task = len(axes)
    pc = doc["position_controller"]
    d = _sized(doc, "position_controller", "d", joints, "joints") if "d" in pc else None
    if d is None and "damping_ratio" not in pc:
        raise CaseError("case key 'position_controller.d' is missing; give d or damping_ratio")
    return {
        "name": doc["name"],
        "impedance": _impedance(doc, task, f"task ({', '.join(axes)})"),
        "controller": JointController(_sized(doc, "position_controller", "p", joints, "joints"),
                                      d, pc.get("damping_ratio")),
        "nullspace_stiffness": _nullspace_stiffness(doc, task, joints),
        "variant": doc["admittance"]["variant"],
        "solver": doc["admittance"]["solver"],
        "document": doc,
        "implementation": implementation_of(doc),
    }


def _impedance(doc: dict, task: int, what: str) -> Impedance:
    """M_d, D_d, K_d (task, task) of a Cartesian case, D_d given or from impedance.damping_ratio."""
    inertia = _sized(doc, "impedance", "inertia", task, what)
    stiffness = _sized(doc, "impedance", "stiffness", task, what)
    damping = impedance_damping(doc, inertia, stiffness)  # raises for both or neither key
    if "damping" in doc["impedance"]:
        damping = _sized(doc, "impedance", "damping", task, what)
    return Impedance(inertia, damping, stiffness)


def impedance_damping(doc: dict, inertia=None, stiffness=None):
    """D_d of a validated case: impedance.damping, or from impedance.damping_ratio zeta by the
    double diagonalization the joint PD uses (M_d = Q^T Q, K_d = Q^T K0 Q, D_d = Q^T 2 zeta
    K0^1/2 Q; 1-DOF: D_d = 2 zeta sqrt(M_d K_d)). A float for the 1-DOF kind, else (m, m).

    Raises CaseError when both keys are given or neither is.
    """
    imp = doc["impedance"]
    if "damping" in imp and "damping_ratio" in imp:
        raise CaseError(f"case keys 'impedance.damping' = {shown(imp['damping'])} and "
                        f"'impedance.damping_ratio' = {imp['damping_ratio']:g} are both given; "
                        "expected one of them (damping_ratio computes the damping)",
                        key="impedance.damping_ratio")
    if "damping" in imp:
        return imp["damping"]
    if "damping_ratio" not in imp:
        raise CaseError("case key 'impedance.damping' is missing; give impedance.damping or "
                        "impedance.damping_ratio", key="impedance.damping")
    ratio = imp["damping_ratio"]
    if doc["kind"] == "one-dof":
        return 2.0 * ratio * math.sqrt(imp["inertia"] * imp["stiffness"])
    inertia = np.array(imp["inertia"], dtype=float) if inertia is None else inertia
    stiffness = np.array(imp["stiffness"], dtype=float) if stiffness is None else stiffness
    return double_diagonalization_damping(inertia, stiffness, ratio)


def _nullspace_stiffness(doc: dict, task: int, joints: int) -> np.ndarray | None:
    """K_n of [nullspace] (n, n), None for M(q0); refused on an arm that is not redundant."""
    section = doc.get("nullspace") or {}
    if "stiffness" not in section:
        return None
    if joints is not None and joints <= task:
        raise CaseError(f"case key 'nullspace.stiffness': the arm has {joints} joints for a "
                        f"{task}-coordinate task, so it has no null space; remove [nullspace]")
    return _sized(doc, "nullspace", "stiffness", joints, "joints")


def check_joint_sizes(doc: dict, joints: int) -> None:
    """CaseError unless the joint-sized keys of a URDF case (position_controller.p and d,
    nullspace.stiffness) have ``joints`` rows: checked after robot.q0, against the URDF's
    chain, so that a q0 of the wrong length is reported as such and not as a gain size."""
    for key in ("p", "d"):
        if key in doc["position_controller"]:
            _sized(doc, "position_controller", key, joints, "joints")
    if "stiffness" in (doc.get("nullspace") or {}):
        _nullspace_stiffness(doc, len(task_axes_of(doc)), joints)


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
        impedance=Impedance(imp["inertia"], impedance_damping(doc), imp["stiffness"]),
        controller=PositionController(pc["p"], d),
        variant=doc["admittance"]["variant"],
        load=Load(load["force"], load["step_time"], load["duration"]),
        document=doc,
        implementation=implementation_of(doc),
    )


def _urdf_case(doc: dict) -> UrdfCase:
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
                        tuple(gravity.tolist()), dict(robot.get("locked_joints", {})),
                        dict(robot.get("xacro_args", {}))),
        load=CartesianLoad(force, contact, load["step_time"], load["duration"]),
        **_cartesian_parts(doc, axes, None),  # sized by check_joint_sizes at the model
    )
