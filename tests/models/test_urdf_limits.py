"""Joint limits of q0 and locked joints, and the messages a first URDF case meets (issue 27)."""

import json
import re

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.case.document import load_case
from fts_analysis.loops.build import closed_loop
from fts_analysis.models.urdf_check import check_urdf_text

pytest.importorskip("pinocchio")
runner = CliRunner()
ARM6_Q0 = [0.0, -1.2, 1.5, -1.87, -1.5708, 0.0]


def _json_error(args):
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 2, result.output
    return json.loads(result.stdout.splitlines()[0])


def test_elbow_past_its_limit_is_an_error_naming_joint_value_and_limit():
    error = _json_error(["check", "arm6", "--set",
                         "robot.q0=[0.0, -1.2, 4.0, -1.87, -1.5708, 0.0]"])
    assert error["key"] == "robot.q0"
    assert "elbow_joint" in error["error"] and "= 4.0 rad" in error["error"]
    assert "-3.1416 to 3.1416" in error["error"]


@pytest.mark.parametrize("value, ok", [(6.2832, True), (6.2833, False), (-6.2833, False)])
def test_the_limit_itself_is_inside(value, ok):
    q0 = list(ARM6_Q0)
    q0[3] = value
    case = load_case("arm6", [f"robot.q0={q0}"])
    if ok:
        closed_loop(case)
    else:
        with pytest.raises(Exception, match=r"wrist_1_joint.*outside its limit"):
            closed_loop(case)


def test_a_locked_joint_past_its_limit_is_an_error():
    error = _json_error(["check", "arm6", "--set", "robot.locked_joints={ wrist_3_joint = 7.0 }",
                         "--set", "robot.q0=[0.0, -1.2, 1.5, -1.87, -1.5708]"])
    assert "wrist_3_joint" in error["error"] and "= 7.0 rad" in error["error"]
    assert "-6.2832 to 6.2832" in error["error"]
    assert error["key"] == "robot.locked_joints.wrist_3_joint"


def test_q0_length_is_reported_before_the_gain_sizes():
    error = _json_error(["check", "arm6", "--set", "robot.q0=[0.0, -1.2, 1.5, -1.87, -1.5708]"])
    assert error["key"] == "robot.q0"
    assert "5 entries; expected 6" in error["error"]
    gains = _json_error(["check", "arm6", "--set", "position_controller.p=[1.0, 2.0, 3.0]"])
    assert gains["key"] == "position_controller.p" and "expected 6x6" in gains["error"]


def test_a_singular_q0_names_the_configuration_and_a_joint_to_move():
    error = _json_error(["check", "arm6", "--set",
                         "robot.q0=[0.0, -1.2, 0.0, -1.87, -1.5708, 0.0]"])
    assert error["key"] == "robot.q0"
    assert "elbow_joint = 0" in error["error"]
    move = re.search(r"move joint '(\w+)' to ([-\d.e]+) \(cond ([\d.e+]+)\)", error["error"])
    assert move, error["error"]
    # the advice holds: the moved q0 is regular (checked by building its loop, cond(J) < 1e4)
    q0 = list(ARM6_Q0)
    q0[2] = 0.0
    names = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
             "wrist_2_joint", "wrist_3_joint"]
    q0[names.index(move.group(1))] = float(move.group(2))
    loop = closed_loop(load_case("arm6", [f"robot.q0={q0}"]))
    cond = np.linalg.cond(loop.model.kinematics(np.array(q0)).jacobian)
    assert cond == pytest.approx(float(move.group(3)), rel=1e-2)


def test_planar_singular_q0_carries_its_key():
    error = _json_error(["check", "paper-L", "--set", "robot.q0=[0.5, 0.0, 0.3]"])
    assert error["key"] == "robot.q0" and "move q0[1]" in error["error"]


def test_a_failing_inertia_condition_suggests_the_smallest_inertia_that_passes():
    small = [2.0, 2.0, 2.0, 0.1, 0.1, 0.1]
    result = runner.invoke(app, ["analyze", "arm6", "--json", "--set",
                                 f"impedance.inertia={small}"])
    check = next(c for c in json.loads(result.stdout)["checks"]
                 if c["name"] == "inertia_condition")
    assert not check["passed"] and "smallest passing impedance.inertia" in check["detail"]
    scale = check["values"]["suggested_scale"]
    # independent route: the condition itself, just above and just below the suggestion
    for factor, passes in ((1.001, True), (0.999, False)):
        inertia = [factor * scale * v for v in small]
        out = runner.invoke(app, ["analyze", "arm6", "--json", "--set",
                                  f"impedance.inertia={inertia}"])
        again = next(c for c in json.loads(out.stdout)["checks"]
                     if c["name"] == "inertia_condition")
        assert again["passed"] is passes


def test_one_dof_inertia_condition_names_the_mass():
    result = runner.invoke(app, ["analyze", "one-dof", "--json", "--set",
                                 "impedance.inertia=0.5"])
    check = next(c for c in json.loads(result.stdout)["checks"]
                 if c["name"] == "inertia_condition")
    assert "must be above M =" in check["detail"]


def test_every_impossible_inertia_is_reported_at_once():
    text = """<robot name="r">
      <link name="a"><inertial><mass value="-1"/>
        <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="b"><inertial><mass value="1"/>
        <inertia ixx="1" iyy="1" izz="5" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    with pytest.raises(Exception, match=r"\(2 links\).*link 'a'.*mass = -1.*link 'b'.*triangle"):
        check_urdf_text(text, "case key 'robot.urdf' = 'x.urdf'")
