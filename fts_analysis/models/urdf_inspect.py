"""What a URDF (or xacro) file holds, for a user writing a first case: its joints, links, frames,
the end-effector and sensor candidates, the total mass and the base wrench at rest.

Plain data (dicts of lists and floats), read from the file's XML for what the file says and
from Pinocchio for the base wrench at the zero pose (q = 0, gravity (0, 0, -9.81) m/s^2 in
the root link's axes, the root link on the sensor).
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

from fts_analysis.errors import CaseError
from fts_analysis.models.urdf_check import check_urdf_file, check_urdf_text
from fts_analysis.models.urdf_source import prepared_xml, resolve_uri
from fts_analysis.models.xacro_source import expand_xacro, is_xacro

GRAVITY = (0.0, 0.0, -9.81)  # [m/s^2] of the base wrench at rest
TOOL_NAMES = ("tool0", "tcp", "flange", "ee_link", "end_effector", "hand_tcp", "tool")


def urdf_document(urdf: str, xacro_args: dict | None = None) -> tuple[Path, str]:
    """(the file, its checked URDF text) of a path or package:// URI, a xacro expanded."""
    path = resolve_uri(urdf)
    if not path.is_file():
        raise CaseError(f"URDF '{urdf}': no such file", key="urdf")
    if is_xacro(path):
        text = expand_xacro(path, xacro_args, urdf)
        check_urdf_text(text, f"URDF '{urdf}'")
        return path, text
    check_urdf_file(str(path), urdf)
    return path, path.read_text(encoding="utf-8")


def _floats(text: str | None, default: str) -> list[float]:
    return [float(v) for v in (text or default).split()]


def _joint(element) -> dict:
    limit, mimic, axis = element.find("limit"), element.find("mimic"), element.find("axis")
    kind = element.get("type")
    limited = limit is not None and kind in ("revolute", "prismatic")
    return {
        "name": element.get("name"), "type": kind,
        "parent": element.find("parent").get("link"), "child": element.find("child").get("link"),
        "axis": _floats(axis.get("xyz") if axis is not None else None, "1 0 0"),
        "lower": float(limit.get("lower", 0.0)) if limited else None,
        "upper": float(limit.get("upper", 0.0)) if limited else None,
        "mimic": None if mimic is None else {
            "joint": mimic.get("joint"), "multiplier": float(mimic.get("multiplier", 1.0)),
            "offset": float(mimic.get("offset", 0.0))},
    }


def _link(element) -> dict:
    inertial = element.find("inertial")
    if inertial is None:
        return {"name": element.get("name"), "mass": 0.0, "com": [0.0, 0.0, 0.0],
                "inertia": None}
    origin, inertia = inertial.find("origin"), inertial.find("inertia")
    return {"name": element.get("name"), "mass": float(inertial.find("mass").get("value")),
            "com": _floats(origin.get("xyz") if origin is not None else None, "0 0 0"),
            "inertia": {k: float(inertia.get(k, 0.0)) for k in
                        ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")} if inertia is not None
            else None}


def _chains(joints: list[dict], root: str) -> dict:
    """{link: [moving joints from the root to it]}."""
    children: dict = {}
    for joint in joints:
        children.setdefault(joint["parent"], []).append(joint)
    chains, stack = {root: []}, [root]
    while stack:
        link = stack.pop()
        for joint in children.get(link, []):
            moving = joint["type"] != "fixed" and joint["mimic"] is None
            chains[joint["child"]] = chains[link] + ([joint["name"]] if moving else [])
            stack.append(joint["child"])
    return chains


def end_effector_candidate(chains: dict) -> str:
    """A tool0-like frame (TOOL_NAMES) at most 2 joints short of the longest chain (a gripper's
    fingers lengthen it), the longest such; else the tip of the longest chain."""
    longest = max(len(c) for c in chains.values())
    for name in TOOL_NAMES:
        tools = [link for link, c in chains.items()
                 if link.endswith(name) and len(c) >= max(longest - 2, 1)]
        if tools:
            return max(tools, key=lambda link: (len(chains[link]), -len(link)))
    tips = [link for link, c in chains.items() if len(c) == longest]
    return sorted(tips, key=lambda link: (len(link), link))[0]


def inspect_urdf(urdf: str, xacro_args: dict | None = None) -> dict:
    """Joints, links, frames, candidates, total mass and base wrench at rest of a URDF."""
    import pinocchio as pin  # Pinocchio (about 0.2 s): only URDF work loads it

    path, text = urdf_document(urdf, xacro_args)
    root = ElementTree.fromstring(text)
    joints = [_joint(j) for j in root.findall("joint")]
    links = [_link(link) for link in root.findall("link")]
    base = sorted({lk["name"] for lk in links} - {j["child"] for j in joints})[0]
    chains = _chains(joints, base)
    end_effector = end_effector_candidate(chains)
    xml, _, _ = prepared_xml(path, urdf, text)
    model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(np.array(GRAVITY), np.zeros(3))
    config = np.concatenate([[0, 0, 0, 0, 0, 0, 1.0], np.zeros(model.nq - 7)])
    wrench = -pin.computeGeneralizedGravity(model, model.createData(), config)[:6]
    return {
        "urdf": urdf, "file": str(path), "robot": root.get("name"),
        "base_link": base,
        "joints": joints,
        "movable_joints": [j["name"] for j in joints if j["type"] != "fixed"],
        "links": links,
        "frames": [lk["name"] for lk in links],
        "end_effector_candidate": end_effector,
        "chain": chains[end_effector],
        "off_chain_joints": [j["name"] for j in joints if j["type"] != "fixed"
                             and j["name"] not in chains[end_effector]],
        "sensor_frame_candidates": [link for link, c in chains.items() if not c],
        "total_mass": float(sum(lk["mass"] for lk in links)),
        "base_wrench_at_rest": {"gravity": list(GRAVITY), "pose": "q = 0",
                                "force": wrench[:3].tolist(), "moment": wrench[3:].tolist()},
    }


def inspection_text(info: dict) -> str:
    """A plain-text view of ``inspect_urdf``'s dict."""
    lines = [f"robot {info['robot']} ({info['file']})", f"base link: {info['base_link']}",
             "joints:"]
    for j in info["joints"]:
        limit = (f", limit {j['lower']:g} to {j['upper']:g}" if j["lower"] is not None else "")
        mimic = f" mimics {j['mimic']['joint']}" if j["mimic"] else ""
        lines += [f"  {j['name']} ({j['parent']} -> {j['child']})",
                  f"    {j['type']}, axis {j['axis']}{limit}{mimic}"]
    lines.append("links:")
    for lk in info["links"]:
        lines.append(f"  {lk['name']}: {lk['mass']:g} kg, centre of mass {lk['com']}")
    lines += [f"end-effector candidate: {info['end_effector_candidate']} (chain of "
              f"{len(info['chain'])} joints: {', '.join(info['chain'])})",
              f"joints off that chain: {', '.join(info['off_chain_joints']) or 'none'}",
              f"sensor frame candidates: {', '.join(info['sensor_frame_candidates'])}",
              f"total mass: {info['total_mass']:.6g} kg",
              "base wrench at rest at q = 0 (gravity -z): force "
              f"{np.round(info['base_wrench_at_rest']['force'], 6).tolist()} N, moment "
              f"{np.round(info['base_wrench_at_rest']['moment'], 6).tolist()} N m"]
    return "\n".join(lines)
