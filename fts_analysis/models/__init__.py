"""Robot models: kinematics, floating-base dynamics and the base wrench F_b."""

from fts_analysis.models.mass_on_sensor import MassOnSensor

__all__ = ["MassOnSensor"]
