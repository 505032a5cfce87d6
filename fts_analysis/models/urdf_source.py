"""URDF files as robot packages ship them: package:// URIs, continuous and mimic joints, joints
locked for the analysis (fingers, grippers), names shared by a link and a joint.

- ``package://PKG/rest`` resolves through ``ROS_PACKAGE_PATH`` (PKG as a folder in, or as, an
  entry), ``AMENT_PREFIX_PATH`` (PREFIX/share/PKG) and the share folder of an installed
  ``example-robot-data`` (share/PKG, and share/example-robot-data/robots/PKG). Nothing is
  downloaded. Mesh references are never opened: the dynamics do not need them.
- A continuous joint becomes a revolute joint (an angle, no limits) before Pinocchio reads the
  file, so that q stays one angle per joint.
- A mimic joint is not coupled: it is locked at multiplier * value + offset when its master is
  locked, and otherwise refused with the lock that would make the file usable.
- ``locked_joints`` = {name: value} builds the reduced model (Pinocchio's buildReducedModel): the
  locked joints are fixed at their values, their bodies welded to their parents.
"""

from __future__ import annotations

import importlib.metadata
import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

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


def _package_candidates(package: str):
    for entry in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        root = Path(entry)
        yield root if root.name == package else root / package
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        yield Path(prefix) / "share" / package
    share = example_robot_data_share()
    if share is not None:
        yield share / package
        yield share / EXAMPLE_ROBOT_DATA / "robots" / package


def resolve_uri(text: str, key: str = "robot.urdf") -> Path:
    """A path for a plain path, ``file://`` or ``package://`` URI; CaseError where no file is."""
    if text.startswith("file://"):
        return Path(text[len("file://"):])
    if not text.startswith("package://"):
        return Path(text)
    package, _, rest = text[len("package://"):].partition("/")
    tried = []
    for root in _package_candidates(package):
        tried.append(str(root))
        if (root / rest).is_file():
            return root / rest
    hint = ("" if example_robot_data_share()
            else f"; example-robot-data is not installed: {INSTALL_HINT}")
    searched = ", ".join(tried) or "nothing (ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are unset)"
    raise CaseError(f"case key '{key}' = '{text}': package '{package}' with '{rest}' not found "
                    f"(searched {searched}){hint}")


def prepared_xml(path: Path, urdf: str) -> tuple[str, dict, dict]:
    """The URDF text with continuous joints made revolute and joints that share a link's name
    renamed; its mimic joints {name: (master, multiplier, offset)}; the renames {old: new}."""
    try:
        root = ElementTree.parse(path).getroot()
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


def reduced_model(model, locks: dict):
    """Pinocchio's buildReducedModel with the joints of ``locks`` fixed at their values."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it

    if not locks:
        return model
    reference = pin.neutral(model)
    ids = []
    for name, value in locks.items():
        joint_id = model.getJointId(name)
        joint = model.joints[joint_id]
        if joint.nq != 1:
            raise CaseError(f"case key 'robot.locked_joints' names '{name}': a joint of "
                            f"{joint.nq} coordinates; only 1-coordinate joints can be locked")
        _within_limits(model, name, joint.idx_q, value)
        reference[joint.idx_q] = value
        ids.append(joint_id)
    return pin.buildReducedModel(model, sorted(ids), np.asarray(reference))


def _within_limits(model, name: str, index: int, value: float) -> None:
    """CaseError unless a locked joint's value lies within its URDF position limits (a
    continuous joint has none: NO_LIMIT)."""
    lower, upper = float(model.lowerPositionLimit[index]), float(model.upperPositionLimit[index])
    slack = 1e-9 * max(1.0, abs(lower), abs(upper))
    if lower - slack <= value <= upper + slack:
        return
    raise CaseError(f"case key 'robot.locked_joints.{name}' = {value!r}: outside the joint's "
                    f"limits in the URDF, {lower:.6g} to {upper:.6g} (rad for a revolute joint, "
                    "m for a prismatic one)", key="robot.locked_joints")


def frame_id(model, name: str) -> int:
    """The frame called ``name``: the link (body frame) where a joint has the same name."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF cases load it

    if model.existFrame(name, pin.FrameType.BODY):
        return model.getFrameId(name, pin.FrameType.BODY)
    return model.getFrameId(name)
