"""Robots nobody here wrote: the URDFs of example-robot-data (the test extra installs it).

Independent routes: Pinocchio's RNEA on a model the test builds itself from the file, a URDF
edited by the test (fingers fixed), the original continuous-joint model, and simulations
against the desired impedance (19).
"""

import json
import re

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.api import analyze, closed_loop, simulate
from fts_analysis.case.document import load_case
from fts_analysis.errors import CaseError
from fts_analysis.models.urdf_arm import load_urdf_arm
from fts_analysis.models.urdf_source import example_robot_data_share, resolve_uri

pin = pytest.importorskip("pinocchio")
SHARE = example_robot_data_share()
pytestmark = pytest.mark.skipif(SHARE is None, reason="example-robot-data is not installed")
runner = CliRunner()
ERD = "package://example-robot-data/robots/"
UR5 = ERD + "ur_description/urdf/ur5_robot.urdf"
PANDA = ERD + "panda_description/urdf/panda.urdf"
PANDA_Q0 = [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]


def rnea_base_wrench(path, q, dq, ddq):
    """F_b = -(root rows of RNEA) for the base at rest at the origin: the wrench the arm exerts
    on the sensor, about the root origin in its axes (here the root is the base link)."""
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = model.createData()
    config = np.concatenate([[0, 0, 0, 0, 0, 0, 1.0], q])
    tau = pin.rnea(model, data, config, np.r_[np.zeros(6), dq], np.r_[np.zeros(6), ddq])
    return -tau[:6]


@pytest.mark.parametrize(("uri", "base", "tip", "n", "extra"), [
    (UR5, "base_link", "tool0", 6, 0),
    (PANDA, "panda_link0", "panda_hand_tcp", 7, 2),  # the fingers held at 0 in RNEA's model
])
def test_base_wrench_equals_rnea(uri, base, tip, n, extra):
    """F_b (5) from the reduced model's M_c, C_1 q', g_b against RNEA of the unreduced file
    (fingers at rest at 0), at random states; 1e-10 of the wrench's size."""
    rng = np.random.default_rng(7)
    locks = {"panda_finger_joint1": 0.0} if extra else {}
    arm = load_urdf_arm(uri, base, tip, np.zeros(n), (0.0, 0.0, -9.81), locked_joints=locks)
    for _ in range(3):
        q, dq, ddq = rng.uniform(-1, 1, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
        ours = arm.base_wrench(q, dq, ddq)
        pad = np.zeros(extra)
        reference = rnea_base_wrench(resolve_uri(uri), np.r_[q, pad], np.r_[dq, pad],
                                     np.r_[ddq, pad])
        assert np.abs(ours - reference).max() < 1e-10 * np.abs(reference).max()


def test_locked_fingers_equal_a_urdf_with_fixed_fingers(tmp_path):
    """locked_joints = {finger1 = 0} (finger2 follows as its mimic) against the same file with
    both finger joints made fixed by the test: the same terms and eigenvalues (1e-9)."""
    text = resolve_uri(PANDA).read_text()
    fixed = re.sub(r'(<joint name="panda_finger_joint[12]" type=")prismatic', r"\1fixed", text)
    assert fixed.count('type="fixed"') == text.count('type="fixed"') + 2
    path = tmp_path / "panda_fixed_fingers.urdf"
    path.write_text(fixed)
    locked = load_case("panda")
    welded = load_case("panda", [f'robot.urdf="{path}"', "robot.locked_joints={}"])
    a_locked, a_welded = closed_loop(locked), closed_loop(welded)
    q = np.array(PANDA_Q0) + 0.1
    dq = np.linspace(-1, 1, 7)
    for one, two in zip(a_locked.model.terms(q, dq), a_welded.model.terms(q, dq)):
        for field in one.__dataclass_fields__:
            assert np.allclose(getattr(one, field), getattr(two, field), rtol=0, atol=1e-12)
    eig_locked = np.sort_complex(analyze(locked).eigenvalues)
    eig_welded = np.sort_complex(analyze(welded).eigenvalues)
    assert np.abs(eig_locked - eig_welded).max() < 1e-9 * np.abs(eig_locked).max()


def test_panda_nullspace_is_stable():
    """Panda (7 joints, 6-D task): the two self-motion modes are found (share > 0.5), lie in
    the left half-plane, and the whole loop passes every check."""
    result = analyze(load_case("panda"))
    check = next(c for c in result.checks if c.name == "nullspace_stable")
    assert check.passed and len(check.values["modes"]) == 2
    assert min(check.values["shares"]) > 0.5
    assert result.passed and len(result.eigenvalues) == 2 * 7 + 2 * 6


def _fidelity(run) -> float:
    """Worst deviation of the task pose from the desired impedance's step response, relative
    to the desired final offset along the force (x)."""
    error = np.abs(run.pose - run.desired_pose).max()
    return float(error / abs(run.desired_pose[-1, 0] - run.x0[0]))


def test_panda_step_response_matches_the_impedance_as_well_as_the_ur5():
    """Same impedance structure, same 5 N step: the redundant Panda's task-space response is
    as close to (19) as the non-redundant UR5's: worst deviation over 3 s, any axis, relative
    to the desired x offset (measured 2.4% and 2.6%; both mostly the static error of the
    finite P under (24))."""
    panda, ur5 = simulate(load_case("panda")), simulate(load_case("ur5"))
    assert panda.success and ur5.success
    assert _fidelity(panda) < 0.03 and _fidelity(panda) <= 1.1 * _fidelity(ur5)


def test_cli_check_simulate_report_panda(tmp_path):
    """The issue's "done when": check, simulate --json and report of the panda preset."""
    assert runner.invoke(app, ["check", "panda"]).exit_code == 0
    out = runner.invoke(app, ["simulate", "panda", "--json"])
    assert out.exit_code == 0 and json.loads(out.stdout)["success"]
    report = tmp_path / "panda.html"
    assert runner.invoke(app, ["report", "panda", "-o", str(report)]).exit_code == 0
    assert "nullspace_stable" in report.read_text()


def test_continuous_joints_are_angles():
    """Kinova's continuous joints (Pinocchio: cos/sin pairs) become one angle each: the
    end-effector placement equals the original model's at (cos q, sin q)."""
    uri = ERD + "kinova_description/robots/kinova.urdf"
    q = np.array([0.3, 2.9, 1.3, -2.07, 1.4, 0.5])
    arm = load_urdf_arm(uri, "base", "j2s6s200_end_effector", q, (0.0, 0.0, -9.81))
    assert arm.n_joints == 6
    original = pin.buildModelFromUrdf(str(resolve_uri(uri)))
    config = []
    for joint, angle in zip(original.joints[1:], q):
        config += [np.cos(angle), np.sin(angle)] if joint.nq == 2 else [angle]
    data = original.createData()
    pin.framesForwardKinematics(original, data, np.array(config))
    theirs = data.oMf[original.getFrameId("j2s6s200_end_effector")].translation
    assert np.abs(arm.kinematics(q).x[:3] - theirs).max() < 1e-12


def test_z1_link_and_joint_of_the_same_name_resolve_to_the_link(write_case):
    """Z1 names a fixed joint and a link 'gripperStator': the link is taken, no traceback."""
    arm = load_urdf_arm(ERD + "z1_description/urdf/z1.urdf", "link00", "gripperStator",
                        [0.0, 1.0, -1.0, 0.3, 0.2, 0.4], (0.0, 0.0, -9.81),
                        locked_joints={"jointGripper": 0.0})
    assert arm.model.frames[arm.end_effector].type == pin.FrameType.BODY


@pytest.mark.parametrize(("overrides", "message"), [
    (["robot.locked_joints={}"], "'panda_finger_joint2' mimics 'panda_finger_joint1'"),
    (["robot.locked_joints={ nope = 0.0 }"], "names 'nope': no such movable joint (joints: "
                                             "panda_joint1"),
    (["robot.locked_joints={ panda_finger_joint1 = 0.0, panda_joint7 = 0.0 }"],
     "'robot.q0' has 7 entries; expected 6, one per joint (panda_joint1"),
    (["robot.end_effector=panda_link7", "robot.locked_joints={ panda_finger_joint1 = 0.0 }"],
     None),
    (['robot.urdf="package://nowhere/robot.urdf"'], "package 'nowhere' with 'robot.urdf' not "
                                                    "found"),
])
def test_joint_and_package_errors_exit_2(overrides, message):
    out = runner.invoke(app, ["check", "panda", *[a for o in overrides for a in ("--set", o)]])
    if message is None:  # an end effector before the hand: fine, the fingers are locked
        assert out.exit_code in (0, 1) and "Traceback" not in out.output
        return
    assert out.exit_code == 2, out.output
    assert message in out.stderr and "Traceback" not in out.stderr


def test_fingers_left_free_are_named(write_case):
    """A joint that does not move the end effector is named with the lock that removes it."""
    with pytest.raises(CaseError, match=r"joint\(s\) jointGripper do not move it; lock them "
                                        r"with robot.locked_joints = \{ jointGripper = 0.0 \}"):
        load_urdf_arm(ERD + "z1_description/urdf/z1.urdf", "link00", "link06",
                      [0.0, 1.0, -1.0, 0.3, 0.2, 0.4, 0.0], (0.0, 0.0, -9.81))


def test_package_uris_resolve_through_ros_and_ament_paths(tmp_path, monkeypatch):
    """package://PKG/... through ROS_PACKAGE_PATH (PKG inside an entry) and AMENT_PREFIX_PATH
    (PREFIX/share/PKG), before example-robot-data."""
    for root in (tmp_path / "ros" / "mybot", tmp_path / "ament" / "share" / "mybot"):
        (root / "urdf").mkdir(parents=True)
        (root / "urdf" / "arm.urdf").write_text("<robot name='x'/>")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    assert resolve_uri("package://mybot/urdf/arm.urdf") == tmp_path / "ros/mybot/urdf/arm.urdf"
    monkeypatch.setenv("ROS_PACKAGE_PATH", "")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "ament"))
    assert resolve_uri("package://mybot/urdf/arm.urdf") == (
        tmp_path / "ament/share/mybot/urdf/arm.urdf")


def test_presets_without_example_robot_data_say_what_to_install(monkeypatch):
    from fts_analysis.models import urdf_source

    monkeypatch.setattr(urdf_source, "example_robot_data_share", lambda: None)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    out = runner.invoke(app, ["check", "panda"])
    assert out.exit_code == 2 and "pip install example-robot-data" in out.stderr
    assert "Traceback" not in out.stderr


def test_a_joint_named_like_a_link_can_be_locked():
    """SO-100 names a revolute joint and a link 'gripper': locking the joint by its name
    builds the reduced model (Pinocchio alone refuses the shared name), and the 5 joints
    left are too few for the spatial task: the message names them, no traceback."""
    with pytest.raises(CaseError, match=r"the chain has 5 joints \(shoulder_pan, shoulder_lift, "
                                        r"elbow_flex, wrist_flex, wrist_roll\); the spatial "
                                        r"task needs at least 6"):
        load_urdf_arm(ERD + "so_arm_description/urdf/so100.urdf", "base", "gripper",
                      np.zeros(5), (0.0, 0.0, -9.81), locked_joints={"gripper": 0.0})
    arm = load_urdf_arm(ERD + "so_arm_description/urdf/so100.urdf", "base", "gripper",
                        [0.0, 1.0, -1.0], (0.0, 0.0, -9.81), task="planar",
                        locked_joints={"gripper": 0.0, "shoulder_pan": 0.0, "wrist_roll": 0.0})
    assert arm.n_joints == 3
