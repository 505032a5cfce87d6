"""The base sensor as it is: its calibration against the one the controller assumes ([sensor]
``gain``, ``misalignment``, ``bias``).

The controller reads F_b through the sensor (5); a sensor whose gain, orientation or zero is
off reads

    F_meas = (I + diag(gain)) R^T F_b + bias

with R the sensor's rotation against the frame the controller assumes (planar: one angle
about z, turning the force and leaving the moment; spatial: a rotation vector, turning the
force and the moment alike; position: a rotation vector turning the force rows it reads).
The admittance then subtracts the gravity it expects from a wrong reading: the remainder is a
phantom force (e.g. ``gain`` g: g times the arm's weight).
This part sits between any base (rigid or compliant) and the admittance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.case.sections import (
    PLANAR_TASK,
    POSITION_TASK,
    SPATIAL_TASK,
    rotation_angles,
)
from fts_analysis.errors import CaseError


def rotation_of(misalignment: np.ndarray, axes: tuple) -> np.ndarray:
    """The (m, m) map R^T of the sensor's wrench components on the task ``axes`` for its
    misalignment: planar one angle [rad] about z; spatial and position a rotation vector
    [rad] (spatial: force and moment, position: the force rows); the 1-DOF none."""
    angles = np.atleast_1d(np.asarray(misalignment, dtype=float))
    if axes == PLANAR_TASK:
        c, s = np.cos(angles[0]), np.sin(angles[0])
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    if axes in (SPATIAL_TASK, POSITION_TASK):
        angle = float(np.linalg.norm(angles))
        k = np.zeros((3, 3)) if angle == 0.0 else _cross(angles / angle)
        r = np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * k @ k  # Rodrigues
        return np.kron(np.eye(len(axes) // 3), r.T)  # on the force (and the moment)
    return np.eye(len(axes))


def _cross(axis: np.ndarray) -> np.ndarray:
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class SensorCalibration:
    """The sensor's errors on the task ``axes``: ``gain`` (m,) relative scale error per axis,
    ``misalignment`` (case/sections.rotation_angles: 1 planar, 3 spatial or position) [rad],
    ``bias`` (m,) [N, N m] of the reading."""

    gain: np.ndarray
    misalignment: np.ndarray
    bias: np.ndarray
    axes: tuple

    def read(self, f_b: np.ndarray) -> np.ndarray:
        """F_meas (m,) of the true base wrench F_b (m,)."""
        return (1.0 + self.gain) * (rotation_of(self.misalignment, self.axes) @ f_b) + self.bias

    def scaled(self, share: float) -> "SensorCalibration":
        """The sensor ``share`` of the way from ideal (0) to this one (1)."""
        return SensorCalibration(share * self.gain, share * self.misalignment,
                                 share * self.bias, self.axes)


CALIBRATION_KEYS = ("gain", "misalignment", "bias")


def sensor_calibration(section: dict | None, axes: tuple) -> SensorCalibration | None:
    """The calibration of a validated [sensor] section on the task ``axes`` (None where it
    sets none of its keys); a number for ``gain`` is one common scale error of every axis."""
    if not section or not any(k in section for k in CALIBRATION_KEYS):
        return None
    sizes = {"gain": len(axes), "misalignment": rotation_angles(axes), "bias": len(axes)}
    return SensorCalibration(*(sized(section, key, sizes[key]) for key in CALIBRATION_KEYS),
                             axes)


def sized(section: dict, key: str, size: int) -> np.ndarray:
    """``section[key]`` (0 where absent) as ``size`` entries: one number for all, or a list of
    exactly ``size``; CaseError otherwise."""
    value = np.atleast_1d(np.asarray(section.get(key, 0.0), dtype=float))
    if value.size == 1:
        return np.full(size, float(value[0]))
    if value.size != size:
        raise CaseError(f"case key 'sensor.{key}' has {value.size} entries; expected one "
                        f"number or {size}", key=f"sensor.{key}")
    return value
