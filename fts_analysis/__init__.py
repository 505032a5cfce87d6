"""fts-analyze: checks for admittance control with a base force/torque sensor.

The method is Ott & Nakamura, "Base Force/Torque Sensing for Position based Cartesian
Impedance Control". Data flows one way: case -> model -> closed loop -> results.
"""

from fts_analysis.errors import CaseError, ConfigurationError, FtsError

__version__ = "0.1.0"
__all__ = ["CaseError", "ConfigurationError", "FtsError", "__version__"]
