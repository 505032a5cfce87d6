"""The typed sections of a case: one frozen dataclass per section, built from a validated
document by case/document.py (every key's type, shape and range checked there, once).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fts_analysis.case.limits import MAX_PD_STEPS, MAX_SAMPLE_TIME, count
from fts_analysis.errors import CaseError, given


@dataclass(frozen=True)
class Contact:
    """A point on link ``link`` (1-based, as the paper numbers them), ``distance`` from its
    joint."""

    link: int
    distance: float


@dataclass(frozen=True)
class FrameContact:
    """A point ``point`` (3,) [m], in the axes and about the origin of URDF frame ``frame``."""

    frame: str
    point: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Impedance:
    """Desired impedance (11)/(19): inertia M_d, damping D_d, stiffness K_d.

    Floats for the 1-DOF case, (m, m) arrays for Cartesian ones.
    """

    inertia: float | np.ndarray
    damping: float | np.ndarray
    stiffness: float | np.ndarray


@dataclass(frozen=True)
class PositionController:
    """PD position controller (7): stiffness gain P and damping gain D."""

    p: float
    d: float


@dataclass(frozen=True)
class Load:
    """A constant external force F_ext, applied as a step at ``step_time`` for ``duration``."""

    force: float
    step_time: float
    duration: float


@dataclass(frozen=True)
class Implementation:
    """The controller as it runs: the admittance every ``sample_time`` [s], F_b through an
    optional low-pass (``filter_cutoff`` [Hz], ``filter_order`` first-order sections) and a
    transport delay of ``delay`` samples. The joint PD is continuous, or sampled with its
    torque held every ``pd_sample_time`` (a whole fraction of ``sample_time``)."""

    sample_time: float
    filter_cutoff: float | None = None
    filter_order: int = 1
    delay: int = 0
    pd_sample_time: float | None = None  # None: the joint PD is continuous

    @property
    def pd_steps(self) -> int:
        """PD updates per admittance period (1 with a continuous PD: one exact step)."""
        if self.pd_sample_time is None:
            return 1
        return int(round(self.sample_time / self.pd_sample_time))


def implementation_of(doc: dict) -> Implementation | None:
    """The [implementation] of a validated document, None where the controller is continuous."""
    section = doc.get("implementation") or {}
    if "sample_time" not in section:
        if section:
            raise CaseError("case key 'implementation.sample_time' is missing; it is required "
                            "when [implementation] sets a filter or a delay")
        return None
    order = section.get("filter_order", 1)
    if order not in (1, 2):
        raise CaseError(f"case key 'implementation.filter_order' = {order}: expected 1 or 2")
    if section["sample_time"] > MAX_SAMPLE_TIME:
        period = given(section["sample_time"])
        raise CaseError(f"case key 'implementation.sample_time' = {period} s:"
                        f" expected at most {MAX_SAMPLE_TIME:g} s (a controller period; the "
                        "sampled analysis searches its margin up to there)")
    pd_period = section.get("pd_sample_time")
    if pd_period is not None:
        ratio = section["sample_time"] / pd_period
        if ratio > MAX_PD_STEPS * (1 + 1e-9):
            raise CaseError(f"case key 'implementation.pd_sample_time' = {pd_period:g} s gives "
                            f"{count(ratio)} PD steps per admittance period (sample_time "
                            f"{section['sample_time']:g} s); the limit is {MAX_PD_STEPS}")
        if pd_period > section["sample_time"] or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise CaseError(f"case key 'implementation.pd_sample_time' = {pd_period:g}: "
                            f"expected sample_time ({section['sample_time']:g} s) divided by a "
                            "whole number")
    return Implementation(section["sample_time"], section.get("filter_cutoff"), order,
                          section.get("delay", 0), pd_period)


@dataclass(frozen=True)
class OneDofCase:
    """The 1-DOF design of Section III: a mass M on a base force sensor."""

    name: str
    mass: float
    impedance: Impedance
    controller: PositionController
    variant: str
    load: Load
    document: dict = field(repr=False, compare=False)  # resolved, as ``show`` prints it
    implementation: Implementation | None = None

    kind = "one-dof"
    axes = ("x",)


@dataclass(frozen=True)
class PlanarRobot:
    """The planar arm of a case: link lengths [m], masses [kg], inertias [kg m^2], q0 [rad]."""

    link_lengths: tuple[float, ...]
    link_masses: tuple[float, ...]
    link_inertias: tuple[float, ...]
    gravity: float
    q0: np.ndarray
    elbow: str


@dataclass(frozen=True)
class JointController:
    """Joint PD (25): P (n, n), and D (n, n) or a damping ratio for double diagonalization."""

    p: np.ndarray
    d: np.ndarray | None
    damping_ratio: float | None


@dataclass(frozen=True)
class CartesianLoad:
    """A constant wrench (f_x, f_y, m_z) at the tip or at ``contact``, stepped at ``step_time``."""

    force: np.ndarray
    contact: Contact | None
    step_time: float
    duration: float


@dataclass(frozen=True)
class CartesianCase:
    """A Cartesian design: the fields every non-1-DOF kind shares; ``robot`` is per kind."""

    name: str
    robot: object
    impedance: Impedance
    controller: JointController
    variant: str
    solver: str
    load: CartesianLoad
    document: dict = field(repr=False, compare=False)
    implementation: Implementation | None = None
    nullspace_stiffness: np.ndarray | None = None  # K_n (n, n) of a redundant arm, or None


@dataclass(frozen=True)
class PlanarCase(CartesianCase):
    """A Cartesian design on the planar arm (Section V); ``robot`` is a PlanarRobot."""

    kind = "planar"
    axes = ("x", "y", "phi")


@dataclass(frozen=True)
class UrdfRobot:
    """A URDF robot: file (absolute path), frames by name, q0 [rad], task, gravity [m/s^2]."""

    urdf: str
    base_link: str
    end_effector: str
    sensor_frame: str | None
    q0: np.ndarray
    task: str
    gravity: tuple
    locked_joints: dict = field(default_factory=dict)  # {joint: value [rad, m]}, fixed
    xacro_args: dict = field(default_factory=dict)  # {name: text} of a xacro robot.urdf


@dataclass(frozen=True)
class UrdfCase(CartesianCase):
    """A Cartesian design on a robot from a URDF file; ``robot`` is a UrdfRobot."""

    kind = "urdf"

    @property
    def axes(self) -> tuple[str, ...]:
        return task_axes_of(self.document)


Case = OneDofCase | PlanarCase | UrdfCase

SPATIAL_TASK = ("x", "y", "z", "rx", "ry", "rz")
PLANAR_TASK = ("x", "y", "phi")
POSITION_TASK = ("x", "y", "z")  # a 3-D position task with a 3-D force, the tip's orientation free
ONE_DOF_TASK = ("x",)
TASKS = {"spatial": SPATIAL_TASK, "planar": PLANAR_TASK, "position": POSITION_TASK}
TRANSLATIONS = ("x", "y", "z")


def task_axes_of(doc: dict) -> tuple[str, ...]:
    """Names of the task coordinates of a validated case document."""
    if doc["kind"] == "one-dof":
        return ONE_DOF_TASK
    if doc["kind"] == "urdf":
        return TASKS[doc["robot"]["task"]]
    return PLANAR_TASK


def translation_rows(axes: tuple[str, ...]) -> list[int]:
    """The translational components of a wrench on the task ``axes``: the 1-DOF [0], planar
    [0, 1], spatial and position [0, 1, 2]."""
    return [i for i, axis in enumerate(axes) if axis in TRANSLATIONS]


def rotation_angles(axes: tuple[str, ...]) -> int:
    """How many angles turn a frame in the task's space: planar one (about z), spatial and
    position three (a rotation vector), the 1-DOF one (nothing to turn: it must be 0)."""
    return 3 if len(translation_rows(axes)) == 3 else 1

# the unit of each task axis, and of the stiffness along it
UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "rx": "rad", "ry": "rad", "rz": "rad"}
STIFFNESS_UNITS = {"m": "N/m", "rad": "N m/rad"}  # K_d's unit by its axis's unit
