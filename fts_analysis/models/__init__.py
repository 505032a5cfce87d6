"""Robot models: kinematics, floating-base dynamics and the base wrench F_b."""

from fts_analysis.models.base import Dynamics, Kinematics, RobotModel
from fts_analysis.models.mass_on_sensor import MassOnSensor
from fts_analysis.models.planar_arm import PlanarArm

__all__ = ["Dynamics", "Kinematics", "MassOnSensor", "PlanarArm", "RobotModel"]
