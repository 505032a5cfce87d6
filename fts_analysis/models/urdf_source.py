"""URDF files as robot packages ship them: package:// URIs, continuous and mimic joints, joints
locked for the analysis (fingers, grippers), names shared by a link and a joint.

- ``package://PKG/rest`` resolves as ROS resolves it (case/packages.py: a package.xml named
  PKG upward from the case file, ``ROS_PACKAGE_PATH`` recursively, ``AMENT_PREFIX_PATH``
  share/PKG, folder names), then in the share folder of an installed ``example-robot-data``
  (share/PKG, and share/example-robot-data/robots/PKG). Nothing is downloaded.
  Mesh references are never opened: the dynamics do not need them.
- A continuous joint becomes a revolute joint (an angle, no limits) before Pinocchio reads the
  file, so that q stays one angle per joint.
- A mimic joint is not coupled: it is locked at multiplier * value + offset when its master is
  locked, and otherwise refused with the lock that would make the file usable.
- ``locked_joints`` = {name: value} builds the reduced model (Pinocchio's buildReducedModel): the
  locked joints are fixed at their values, their bodies welded to their parents.
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

from fts_analysis.case.packages import find_package
from fts_analysis.errors import CaseError

EXAMPLE_ROBOT_DATA = "example-robot-data"
INSTALL_HINT = f'pip install {EXAMPLE_ROBOT_DATA}  (or: pip install "fts-analyze[robots]")'
NO_LIMIT = "1e9"  # [rad] limits given to a continuous joint turned revolute


def example_robot_data_share() -> Path | None:
    """The share folder of an installed example-robot-data (a cmeel wheel), or None."""
    try:
        dist = importlib.metadata.distribution(EXAMPLE_ROBOT_DATA)
    except importlib.metadata.PackageNotFoundError:
        return None
    share = Path(str(dist.locate_file("cmeel.prefix/share")))
    return share if (share / EXAMPLE_ROBOT_DATA).is_dir() else None


def resolve_uri(text: str, key: str = "robot.urdf", start: Path | None = None) -> Path:
    """A path for a plain path, ``file://`` or ``package://`` URI; CaseError where no file is.

    A package is looked up as ROS does (case/packages.py: package.xml upward from ``start``,
    ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, folder names), then in an installed
    example-robot-data; the message of an unresolved one lists every place looked at."""
    if text.startswith("file://"):
        return Path(text[len("file://"):])
    if not text.startswith("package://"):
        return Path(text)
    package, _, rest = text[len("package://"):].partition("/")
    folder, tried = find_package(package, start)
    if folder is not None:
        if (folder / rest).is_file():
            return folder / rest
        tried.append(f"{folder / rest} (package '{package}' found, but not this file)")
    share = example_robot_data_share()
    if share is not None:
        for root in (share / package, share / EXAMPLE_ROBOT_DATA / "robots" / package):
            tried.append(f"{root} (example-robot-data)")
            if (root / rest).is_file():
                return root / rest
    hint = ("" if share else f"; example-robot-data is not installed: {INSTALL_HINT}")
    searched = "; ".join(tried) or "nothing (ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are unset)"
    raise CaseError(f"case key '{key}' = '{text}': package '{package}' with '{rest}' not found "
                    f"(looked in: {searched}){hint}", key=key)


def prepared_xml(path: Path, urdf: str, text: str | None = None) -> tuple[str, dict, dict]:
    """The URDF text with continuous joints made revolute and joints that share a link's name
    renamed; its mimic joints {name: (master, multiplier, offset)}; the renames {old: new}.
    ``text``: the URDF itself (an expanded xacro), read instead of ``path``."""
    try:
        root = (ElementTree.fromstring(text) if text is not None
                else ElementTree.parse(path).getroot())
    except (ElementTree.ParseError, OSError) as err:
        raise CaseError(f"case key 'robot.urdf' = '{urdf}': not a valid URDF ({err})") from None
    renamed = _rename_shadowed_joints(root)
    mimics = {}
    for joint in root.iter("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ElementTree.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", f"-{NO_LIMIT}")
            limit.set("upper", NO_LIMIT)
        mimic = joint.find("mimic")
        if mimic is not None:
            mimics[joint.get("name")] = (renamed.get(mimic.get("joint"), mimic.get("joint")),
                                         float(mimic.get("multiplier", 1.0)),
                                         float(mimic.get("offset", 0.0)))
            joint.remove(mimic)
    return ElementTree.tostring(root, encoding="unicode"), mimics, renamed


def _rename_shadowed_joints(root) -> dict:
    """Joints named like a link get a "_joint" suffix (Pinocchio's buildReducedModel refuses
    a name shared by two frames); links keep their names, so end effectors resolve to links."""
    links = {link.get("name") for link in root.iter("link")}
    names = {joint.get("name") for joint in root.iter("joint")}
    renamed = {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        if name in links:
            new = name + "_joint"
            while new in links or new in names:
                new += "_"
            joint.set("name", new)
            renamed[name] = new
    return renamed


def resolved_locks(model, locked: dict, mimics: dict, renamed: dict | None = None) -> dict:
    """{joint name: value} to lock: the given ones, plus mimic joints whose master is locked.

    A locked name that a rename moved (``renamed``) is taken under its new name. CaseError for
    an unknown joint, and for a mimic joint left free."""
    renamed = renamed or {}
    locked = {renamed.get(name, name): value for name, value in locked.items()}
    movable = list(model.names[2:])  # after "universe" and the free-flyer "root_joint"
    for name in locked:
        if name not in movable:
            raise CaseError(f"case key 'robot.locked_joints' names '{name}': no such movable "
                            f"joint (joints: {', '.join(movable)})")
    locks = dict(locked)
    for name, (master, multiplier, offset) in mimics.items():
        if name not in movable or name in locks:
            continue
        if master in locks:
            locks[name] = multiplier * locks[master] + offset
            continue
        raise CaseError(f"joint '{name}' mimics '{master}' (multiplier {multiplier:g}, offset "
                        f"{offset:g}); fts-analyze does not couple joints: lock the master, "
                        f"robot.locked_joints = {{ {master} = 0.0 }}, and the mimic joint "
                        "follows it")
    return locks


LIMIT_SLACK = 1e-9  # [rad, m] rounding in a q0 written from the URDF's own limit


def joint_limits(model) -> dict:
    """{joint name: (lower, upper, unit)} of the 1-coordinate joints of a free-flyer model that
    have a <limit> (a continuous joint, made revolute with +-NO_LIMIT, has none)."""
    out = {}
    for joint_id in range(2, model.njoints):
        joint = model.joints[joint_id]
        if joint.nq != 1:
            continue
        lower = float(model.lowerPositionLimit[joint.idx_q])
        upper = float(model.upperPositionLimit[joint.idx_q])
        if not (-float(NO_LIMIT) < lower <= upper < float(NO_LIMIT)):
            continue
        unit = "m" if "Prismatic" in joint.shortname() or joint.shortname()[10:11] == "P" else "rad"
        out[model.names[joint_id]] = (lower, upper, unit)
    return out


def check_within_limits(key: str, name: str, value: float, limits: dict) -> None:
    """CaseError when joint ``name`` at ``value`` is outside its URDF <limit>."""
    if name not in limits:
        return
    lower, upper, unit = limits[name]
    if not lower - LIMIT_SLACK <= value <= upper + LIMIT_SLACK:
        raise CaseError(f"case key '{key}': joint '{name}' = {value!r} {unit} is outside its "
                        f"limit {lower:g} to {upper:g} {unit} (the URDF's <limit>); expected a "
                        "value inside it", key=key.split("[")[0])


def check_q0_limits(model, q0) -> None:
    """CaseError naming the first q0 entry outside its joint's limit (the model after locks)."""
    limits = joint_limits(model)
    for i, value in enumerate(np.asarray(q0, dtype=float)):
        check_within_limits(f"robot.q0[{i}]", model.names[2 + i], float(value), limits)


def reduced_model(model, locks: dict):
    """Pinocchio's buildReducedModel with the joints of ``locks`` fixed at their values."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it

    if not locks:
        return model
    reference = pin.neutral(model)
    limits = joint_limits(model)
    ids = []
    for name, value in locks.items():
        joint_id = model.getJointId(name)
        joint = model.joints[joint_id]
        if joint.nq != 1:
            raise CaseError(f"case key 'robot.locked_joints' names '{name}': a joint of "
                            f"{joint.nq} coordinates; only 1-coordinate joints can be locked")
        check_within_limits(f"robot.locked_joints.{name}", name, value, limits)
        reference[joint.idx_q] = value
        ids.append(joint_id)
    return pin.buildReducedModel(model, sorted(ids), np.asarray(reference))


def frame_id(model, name: str) -> int:
    """The frame called ``name``: the link (body frame) where a joint has the same name."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it

    if model.existFrame(name, pin.FrameType.BODY):
        return model.getFrameId(name, pin.FrameType.BODY)
    return model.getFrameId(name)
