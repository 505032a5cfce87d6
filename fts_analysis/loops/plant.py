"""The plant as it is, where a case's [plant] section makes it differ from the controller's model.

- 1-DOF: ``mass`` replaces M, ``payload`` adds to it.
- planar: ``link_masses`` replace the masses, ``com`` moves each link's centre of mass
  (in its frame), ``payload`` is a point mass at the tip
  (``payload_com`` off it, in the tip's frame); the plant
  is then the arm written as a URDF (models/planar_urdf.py) and run by Pinocchio, which
  reproduces PlanarArm term by term (tests/models/test_urdf_arm.py).
- urdf: ``mass_scale`` scales every body, ``com`` moves each moving joint's body's centre
  of mass (in the joint's frame), ``payload`` is a point mass at the end effector
  (``payload_com`` off its origin, in its frame).
"""

from __future__ import annotations

from dataclasses import dataclass

from fts_analysis.errors import CaseError
from fts_analysis.models.base import RobotModel
from fts_analysis.models.mass_on_sensor import MassOnSensor
from fts_analysis.models.planar_arm import PlanarArm
from fts_analysis.models.planar_urdf import planar_urdf
from fts_analysis.models.urdf_arm import load_urdf_arm, planar_arm_from_xml


def plant_model(case, share: float = 1.0) -> RobotModel | None:
    """The plant's robot model, or None where it is the controller's own.

    ``share`` in [0, 1] takes that share of the way from the controller's model (0) to the
    case's [plant] (1): every mass, scale and payload interpolated linearly (the payload's
    centre of mass stays where [plant] puts it, so its moment grows with its mass). The
    equilibrium's homotopy in the model error walks along it (CartesianLoop.continuation).
    """
    section = case.document.get("plant")
    if not section or set(section) <= {"pd_gain"}:
        return None  # no [plant], or its PD gain error alone (CartesianLoop.pd_scale)

    def between(model_value, plant_value):
        return model_value + share * (plant_value - model_value)

    payload = between(0.0, section.get("payload", 0.0))
    com = None if "com" not in section else [[share * v for v in point]
                                             for point in section["com"]]
    if case.kind == "one-dof":
        return MassOnSensor(between(case.mass, section.get("mass", case.mass)) + payload)
    if case.kind == "planar":
        r = case.robot
        masses = section.get("link_masses", list(r.link_masses))
        if len(masses) != len(r.link_lengths):
            raise CaseError(f"case key 'plant.link_masses' has {len(masses)} entries; expected "
                            f"{len(r.link_lengths)}, one per link", key="plant.link_masses")
        return planar_pinocchio_arm(r, [between(a, b) for a, b in zip(r.link_masses, masses)],
                                    payload, section.get("payload_com", (0.0, 0.0)), com)

    r = case.robot
    return load_urdf_arm(r.urdf, r.base_link, r.end_effector, r.q0, r.gravity, r.task,
                         r.sensor_frame, payload, between(1.0, section.get("mass_scale", 1.0)),
                         r.locked_joints, r.xacro_args,
                         section.get("payload_com", (0.0, 0.0, 0.0)), com)


@dataclass(frozen=True)
class PlantPath:
    """share -> the plant's model that share of the way from the controller's model to the
    case's [plant] (plant_model); the path the equilibrium's model-error homotopy follows."""

    case: object

    def __call__(self, share: float) -> RobotModel | None:
        return plant_model(self.case, share)


def plant_path(case) -> PlantPath | None:
    """The case's PlantPath, or None without a [plant]."""
    return PlantPath(case) if set(case.document.get("plant") or {}) - {"pd_gain"} else None


def pd_scale(case) -> float:
    """The plant's PD gains against the design's: 1 + plant.pd_gain."""
    return 1.0 + (case.document.get("plant") or {}).get("pd_gain", 0.0)


def planar_pinocchio_arm(robot, masses=None, payload: float = 0.0, payload_com=(0.0, 0.0),
                         com=None):
    """A case's planar arm (PlanarRobot) through its URDF in Pinocchio, a UrdfArm with the
    planar task: optionally other link masses and a point-mass payload at the tip
    (``payload_com`` [m] off it, in the tip's frame) and each link's centre of mass moved by
    ``com`` [m] (one (x, y) per link, in its frame)."""
    xml = planar_urdf(robot.link_lengths, robot.link_masses if masses is None else masses,
                      robot.link_inertias, payload, payload_com, com)
    return planar_arm_from_xml(xml, robot.q0, robot.gravity)


def scaled_plant(case, scale: float) -> RobotModel:
    """The controller's model with every mass (and inertia) times ``scale``, as a plant: the
    model error of model_sensitivity (no payload, no [plant])."""
    if case.kind == "one-dof":
        return MassOnSensor(case.mass * scale)
    r = case.robot
    if case.kind == "planar":  # the closed-form arm, as the model: no Pinocchio for it
        return PlanarArm(tuple(r.link_lengths), tuple(m * scale for m in r.link_masses),
                         r.gravity, tuple(i * scale for i in r.link_inertias))
    return load_urdf_arm(r.urdf, r.base_link, r.end_effector, r.q0, r.gravity, r.task,
                         r.sensor_frame, 0.0, scale, r.locked_joints, r.xacro_args)
