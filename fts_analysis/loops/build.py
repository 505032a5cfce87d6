"""The closed loop of a case: the robot model its [robot] names, under the joint PD and the
admittance it sets (loops/cartesian.py), on the 1-DOF, planar or URDF model."""

from __future__ import annotations

import numpy as np

from fts_analysis.case.document import check_joint_sizes
from fts_analysis.case.sections import Case, PlanarCase, UrdfCase
from fts_analysis.errors import CaseError, ConfigurationError
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.one_dof import one_dof_loop
from fts_analysis.loops.plant import pd_scale, plant_model, plant_path
from fts_analysis.loops.sensor import sensor_calibration
from fts_analysis.models.planar_arm import PlanarArm, require_regular
from fts_analysis.models.urdf_arm import load_urdf_arm
from fts_analysis.models.urdf_source import check_q0_limits, joint_limits

CONDITION_LIMIT = 1e4  # cond(J), cond(J_b) above this at q0 fail the conditioning check


def planar_loop(case: PlanarCase) -> CartesianLoop:
    """The closed loop of a planar case; raises ConfigurationError at a singular q0."""
    r = case.robot
    arm = PlanarArm(r.link_lengths, r.link_masses, r.gravity, r.link_inertias)
    require_regular(arm, r.q0, key="robot.q0")
    return CartesianLoop(
        model=arm,
        impedance=case.impedance,
        p=case.controller.p,
        d=case.controller.d,
        damping_ratio=case.controller.damping_ratio or 0.0,
        q0=r.q0,
        variant=case.variant,
        solver=case.solver,
        contact=case.load.contact,
        elbow=r.elbow,
        plant_model=plant_model(case),
        nullspace_stiffness=case.nullspace_stiffness,
        plant_path=plant_path(case),
        calibration=sensor_calibration(case.document.get("sensor"), arm.axes),
        pd_scale=pd_scale(case),
    )


def urdf_loop(case: UrdfCase) -> CartesianLoop:
    """The closed loop of a URDF case; CaseError for bad frames, ConfigurationError at a
    singular q0."""
    r = case.robot
    arm = load_urdf_arm(r.urdf, r.base_link, r.end_effector, r.q0, r.gravity, r.task,
                        r.sensor_frame, locked_joints=r.locked_joints,
                        xacro_args=r.xacro_args)
    check_q0_limits(arm.model, r.q0)  # the case's q0; the model alone takes any reference q
    check_joint_sizes(case.document, arm.n_joints)
    contact = case.load.contact
    if contact is not None:
        _require_robot_frame(arm.model, contact.frame)
    cond = float(np.linalg.cond(arm.kinematics(r.q0).jacobian))
    if cond > CONDITION_LIMIT:
        names = [arm.model.names[2 + i] for i in range(arm.n_joints)]
        pose = ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, r.q0))
        raise ConfigurationError(f"q0 = {np.round(r.q0, 6).tolist()}: the Jacobian J is "
                                 f"singular or nearly so (cond {cond:.3g}) at {pose}; "
                                 f"{_regular_move(arm, r.q0, names)}", key="robot.q0")
    return CartesianLoop(model=arm, impedance=case.impedance, p=case.controller.p,
                         d=case.controller.d, damping_ratio=case.controller.damping_ratio or 0.0,
                         q0=r.q0, variant=case.variant, solver=case.solver, contact=contact,
                         plant_model=plant_model(case),
                         nullspace_stiffness=case.nullspace_stiffness,
                         plant_path=plant_path(case),
                         calibration=sensor_calibration(case.document.get("sensor"), arm.axes),
                         pd_scale=pd_scale(case))


SINGULAR_STEPS = (0.3, -0.3, 0.6, -0.6)  # [rad, m] the moves of one joint _regular_move tries


def _regular_move(arm, q0: np.ndarray, names: list[str]) -> str:
    """Advice for a singular q0: the one-joint move (within the joint's limits) that makes J
    best conditioned, found by trying SINGULAR_STEPS on each joint."""
    limits = joint_limits(arm.model)
    best = None
    for i, name in enumerate(names):
        lower, upper, _ = limits.get(name, (-np.inf, np.inf, ""))
        for step in SINGULAR_STEPS:
            q = np.array(q0, dtype=float)
            q[i] += step
            if not lower <= q[i] <= upper:
                continue
            moved = float(np.linalg.cond(arm.kinematics(q).jacobian))
            if best is None or moved < best[0]:
                best = (moved, name, float(q[i]))
    if best is None or best[0] > CONDITION_LIMIT:
        return "no single-joint move of up to 0.6 rad makes it regular: choose another q0"
    moved, name, value = best
    return (f"move joint '{name}' to {value:.6g} (cond {moved:.3g}), or choose a q0 away "
            "from the singularity")


def robot_frames(model) -> list[str]:
    """The frames of the robot above the sensor: every link and frame of the URDF, without
    the two the free-flyer model adds (``universe``, the fixed world, and ``root_joint``, the
    free-flyer joint itself), neither of which is a body the sensor carries."""
    return [f.name for f in model.frames if f.parentJoint != 0
            and not (f.parentJoint == 1 and f.name == model.names[1])]


def _require_robot_frame(model, frame: str) -> None:
    """CaseError unless ``frame`` is one of robot_frames(model)."""
    frames = robot_frames(model)
    if frame in frames:
        return
    what = ("no such link or frame in the URDF" if not model.existFrame(frame) else
            "not a body of the robot above the sensor (a frame of the floating-base model)")
    listed = ", ".join(frames[:40]) + (", ..." if len(frames) > 40 else "")
    raise CaseError(f"case key 'load.contact_frame' = '{frame}': {what}; expected a link or "
                    f"frame of the robot ({listed})", key="load.contact_frame")


def cartesian_loop(case) -> CartesianLoop:
    """The closed loop of a planar or URDF case."""
    return urdf_loop(case) if case.kind == "urdf" else planar_loop(case)


def closed_loop(case: Case) -> CartesianLoop:
    """The closed loop of a case (the 1-DOF case runs the same loop with n = m = 1)."""
    return one_dof_loop(case) if case.kind == "one-dof" else cartesian_loop(case)
