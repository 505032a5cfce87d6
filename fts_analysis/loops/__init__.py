"""Closed loops: plant, position controller, measured base wrench and admittance in one object."""
