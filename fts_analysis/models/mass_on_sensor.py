"""The 1-DOF model of Section III (Fig. 2): a mass M driven by an actuator force F on a base sensor.

In the terms of the general model (Table I): q = x, M_c = M, J = J_b = 1, C_1 = 0, g_b = 0.
Sign convention as in (1): the sensor wrench F_b enters the base equation as -F_b.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MassOnSensor:
    """A single mass on a base force sensor.

    Parameters
    ----------
    mass : float
        M [kg], > 0.
    """

    mass: float

    def forward_dynamics(self, force: float, f_ext: float) -> float:
        """Acceleration from (8): M x'' = F + F_ext."""
        return (force + f_ext) / self.mass

    def base_wrench(self, ddx: float, f_ext: float) -> float:
        """Base force from (9): F_b = F_ext - M x'' (valid for any motion, not only (8))."""
        return f_ext - self.mass * ddx
