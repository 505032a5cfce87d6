"""models/: robot models, one file per kind, each holding no state but its workspace: kinematics,
floating-base dynamics and the base wrench F_b (5) of the mass on a sensor, the planar n-link
arm and URDF arms through Pinocchio; a URDF's XML, tree and inertias are checked here.

May import: case, numerics, generated, errors.
"""

from fts_analysis.models.base import Dynamics, Kinematics, RobotModel
from fts_analysis.models.mass_on_sensor import MassOnSensor
from fts_analysis.models.planar_arm import PlanarArm

__all__ = ["Dynamics", "Kinematics", "MassOnSensor", "PlanarArm", "RobotModel"]
