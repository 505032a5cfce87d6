"""A URDF file checked before Pinocchio reads it: well-formed, a tree, physical inertias.

Pinocchio trusts its input: a kinematic loop can crash the process, and a NaN or negative
mass passes into the dynamics. Every problem here is a CaseError naming the link or joint.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

from fts_analysis.errors import CaseError, clip

MAX_URDF_BYTES = 50_000_000  # a URDF without meshes is kilobytes; meshes live in other files
INERTIA_TOLERANCE = 1e-9  # relative to the trace: rounding in published inertias


def check_urdf_file(path: str, shown_as: str | None = None) -> None:
    """CaseError unless ``path`` is a URDF whose links form a tree with valid inertias;
    messages name it ``shown_as`` (the case's own value, e.g. a package:// URI)."""
    where = f"case key 'robot.urdf' = '{shown_as or path}'"
    try:
        size = Path(path).stat().st_size
        if size > MAX_URDF_BYTES:
            raise CaseError(f"{where}: {size} bytes; a URDF may have at most {MAX_URDF_BYTES}",
                            key="robot.urdf")
        text = Path(path).read_bytes()
    except OSError as err:
        raise CaseError(f"{where}: cannot be read ({err.strerror or err})",
                        key="robot.urdf") from None
    check_urdf_text(text, where)


def check_urdf_text(text: bytes | str, where: str) -> None:
    """The checks of check_urdf_file on the URDF's text."""
    if not text.strip():
        raise CaseError(f"{where}: the file is empty; expected a URDF (<robot> ... </robot>)",
                        key="robot.urdf")
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as err:
        raise CaseError(f"{where}: not well-formed XML ({err}); expected a URDF",
                        key="robot.urdf") from None
    if root.tag != "robot":
        raise CaseError(f"{where}: the root element is <{clip(root.tag, 40)}>; expected a URDF "
                        "whose root is <robot>", key="robot.urdf")
    links = [link.get("name") for link in root.findall("link")]
    if not links:
        raise CaseError(f"{where}: no <link> elements; expected a URDF robot", key="robot.urdf")
    problems = [p for p in (_inertial_problem(link, where) for link in root.findall("link")) if p]
    if problems:  # every impossible inertia at once: a published file often has several
        more = f" ({len(problems)} links)" if len(problems) > 1 else ""
        raise CaseError(f"{where}{more}: " + "; ".join(problems), key="robot.urdf")
    for joint in root.findall("joint"):
        _check_joint_numbers(joint, where)
    _check_tree(root, set(links), where)


JOINT_NUMBERS = {"origin": (("xyz", 3), ("rpy", 3)), "axis": (("xyz", 3),),
                 "limit": (("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1)),
                 "mimic": (("multiplier", 1), ("offset", 1))}


def _check_joint_numbers(joint, where: str) -> None:
    """Every number a joint's elements give (origin, axis, limit, mimic) is finite: CaseError
    naming the file, the joint, the element and the value otherwise."""
    name = clip(joint.get("name", "?"), 60)
    for tag, attributes in JOINT_NUMBERS.items():
        element = joint.find(tag)
        if element is None:
            continue
        for attribute, size in attributes:
            raw = element.get(attribute)
            if raw is None:
                continue
            try:
                values = [float(v) for v in raw.split()]
            except ValueError:
                values = []
            if len(values) != size or not all(math.isfinite(v) for v in values):
                what = "a finite number" if size == 1 else f"{size} finite numbers"
                raise CaseError(f"{where}: joint '{name}' <{tag} {attribute}="
                                f"{clip(raw, 30)!r}>; expected {what}", key="robot.urdf")


def _check_tree(root, links: set, where: str) -> None:
    """Every joint joins two known links, every link has at most one parent, and following
    parents never returns to a link (no kinematic loop); one root link."""
    parent_of: dict[str, str] = {}
    for joint in root.findall("joint"):
        name = joint.get("name", "?")
        parent, child = joint.find("parent"), joint.find("child")
        parent = parent.get("link") if parent is not None else None
        child = child.get("link") if child is not None else None
        for role, link in (("parent", parent), ("child", child)):
            if link not in links:
                raise CaseError(f"{where}: joint '{name}' has {role} link '{link}', which is "
                                "not a <link> of the URDF", key="robot.urdf")
        if child in parent_of:
            raise CaseError(f"{where}: link '{child}' is the child of two joints (a kinematic "
                            "loop); a URDF describes a tree", key="robot.urdf")
        parent_of[child] = parent
    for start in parent_of:
        seen, link = {start}, parent_of[start]
        while link in parent_of:
            if link in seen:
                raise CaseError(f"{where}: the joints form a kinematic loop through link "
                                f"'{link}'; a URDF describes a tree", key="robot.urdf")
            seen.add(link)
            link = parent_of[link]
    roots = sorted(links - set(parent_of))
    if len(roots) != 1:
        raise CaseError(f"{where}: {len(roots)} root links ({', '.join(roots[:5])}); expected "
                        "one link that is no joint's child", key="robot.urdf")


def _number(element, attribute: str, what: str) -> float:
    raw = element.get(attribute) if element is not None else None
    try:
        return float(raw)
    except (TypeError, ValueError):
        raise CaseError(f"{what}: {attribute} = {clip(raw, 30)!r}; expected a number") from None


def _inertial_problem(link, where: str) -> str | None:
    """What is impossible about a link's <inertial> (None: nothing). Mass finite and > 0 (0
    only for a massless placeholder), inertia finite, positive semi-definite, with principal
    moments that satisfy the triangle inequality."""
    inertial = link.find("inertial")
    if inertial is None:
        return None  # a massless frame; the mass matrix check finds a chain without any mass
    what = f"link '{link.get('name')}'"
    mass = _number(inertial.find("mass"), "value", f"{where}: {what} <mass>")
    element = inertial.find("inertia")
    moments = {a: (_number(element, a, f"{where}: {what} <inertia>")
                   if element is not None else 0.0)
               for a in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    values = [mass, *moments.values()]
    if not all(math.isfinite(v) for v in values):
        return (f"{what}: mass {mass:g} kg and inertia {_show(moments)}; expected "
                "finite numbers")
    if mass < 0 or (mass == 0 and any(moments.values())):
        return (f"{what}: mass = {mass:g} kg; expected a positive mass (0 only for a "
                "link without inertia)")
    tensor = np.array([[moments["ixx"], moments["ixy"], moments["ixz"]],
                       [moments["ixy"], moments["iyy"], moments["iyz"]],
                       [moments["ixz"], moments["iyz"], moments["izz"]]])
    principal = np.linalg.eigvalsh(tensor)
    slack = INERTIA_TOLERANCE * max(float(np.abs(principal).sum()), 1e-300)
    if principal[0] < -slack:
        return (f"{what}: inertia {_show(moments)} has a negative principal moment "
                f"({principal[0]:.6g} kg m^2); expected a positive semi-definite tensor")
    if principal[2] > principal[0] + principal[1] + slack:
        return (f"{what}: principal moments {', '.join(f'{p:.6g}' for p in principal)}"
                " kg m^2 break the triangle inequality (the largest exceeds the sum of "
                "the other two); no rigid body has this inertia")
    return None


def _show(moments: dict) -> str:
    return "(" + ", ".join(f"{k} {v:g}" for k, v in moments.items()) + ")"


def check_mass_matrix(mass: np.ndarray, where: str, massless) -> None:
    """CaseError unless the joint-space mass matrix (n, n) at q0 is finite and positive
    definite; ``massless()`` lists the links without an <inertial>, for the message."""
    if not np.all(np.isfinite(mass)):
        raise CaseError(f"{where}: the joint-space mass matrix at q0 is not finite",
                        key="robot.urdf")
    eigenvalues = np.linalg.eigvalsh((mass + mass.T) / 2)
    if eigenvalues[0] <= 1e-12 * max(eigenvalues[-1], 1e-300) or eigenvalues[-1] <= 0:
        names = massless()
        links = f" (links without <inertial>: {', '.join(names)})" if names else ""
        raise CaseError(f"{where}: the joint-space mass matrix at q0 is singular (eigenvalues "
                        f"{eigenvalues[0]:.3g} to {eigenvalues[-1]:.3g}){links}; every moving "
                        "joint must move some mass or inertia", key="robot.urdf")


def massless_links(path: str, text: str | None = None) -> list[str]:
    """Names of the links of a (checked) URDF file (or its ``text``) without an <inertial>."""
    root = ElementTree.fromstring(text) if text is not None else ElementTree.parse(path).getroot()
    return [link.get("name") for link in root.findall("link") if link.find("inertial") is None]
