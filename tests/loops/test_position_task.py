"""task = "position": a 3-D position task with a 3-D force, on any arm of 3 or more joints.

The independent route where it applies: a Cartesian gantry (three prismatic joints along x, y, z,
no gravity) on the sensor is three 1-DOF masses on a base sensor (M_c = M diagonal, J = J_b = I,
C_1 = 0, g_b = 0), so its loop's eigenvalues are those of three 1-DOF loops (14)-(15), each with
the mass its joint carries.
"""

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.case.document import load_case

MASSES = (2.0, 1.5, 1.0)  # links 1 (x carriage), 2 (y carriage), 3 (z slide)
GAINS = {"inertia": (6.0, 5.0, 4.0), "damping": (40.0, 35.0, 30.0),
         "stiffness": (120.0, 100.0, 80.0), "p": (5000.0, 4000.0, 3000.0)}


def _gantry_urdf() -> str:
    links = ['<link name="base_link"><inertial><mass value="5.0"/><inertia ixx="0.1" ixy="0" '
             'ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>']
    joints = []
    for k, (axis, mass) in enumerate(zip(("1 0 0", "0 1 0", "0 0 1"), MASSES), start=1):
        parent = "base_link" if k == 1 else f"link{k - 1}"
        links.append(f'<link name="link{k}"><inertial><origin xyz="0.05 0.02 0.01"/>'
                     f'<mass value="{mass}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
                     'iyz="0" izz="0.01"/></inertial></link>')
        joints.append(f'<joint name="slide{k}" type="prismatic"><parent link="{parent}"/>'
                      f'<child link="link{k}"/><origin xyz="0 0 0.1"/><axis xyz="{axis}"/>'
                      '<limit lower="-1" upper="1" effort="100" velocity="1"/></joint>')
    links.append('<link name="tool0"/>')
    joints.append('<joint name="tool" type="fixed"><parent link="link3"/><child link="tool0"/>'
                  '<origin xyz="0 0 0.05"/></joint>')
    return '<?xml version="1.0"?>\n<robot name="gantry">' + "".join(links + joints) + "</robot>"


def _gantry_case(tmp_path, variant: str):
    (tmp_path / "gantry.urdf").write_text(_gantry_urdf())
    vector = {k: "[" + ", ".join(repr(v) for v in values) + "]" for k, values in GAINS.items()}
    (tmp_path / "gantry.toml").write_text(f'''kind = "urdf"
name = "gantry"
[robot]
urdf = "gantry.urdf"
base_link = "base_link"
end_effector = "tool0"
q0 = [0.0, 0.0, 0.0]
task = "position"
gravity = [0.0, 0.0, 0.0]
[impedance]
inertia = {vector["inertia"]}
damping = {vector["damping"]}
stiffness = {vector["stiffness"]}
[position_controller]
p = {vector["p"]}
damping_ratio = 0.7
[admittance]
variant = "{variant}"
[load]
force = [1.0, 2.0, 3.0]
duration = 2.0
''')
    return load_case(str(tmp_path / "gantry.toml"))


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_a_gantry_position_task_is_three_one_dof_loops(tmp_path, variant):
    result = api.analyze(_gantry_case(tmp_path, variant))
    carried = np.cumsum(MASSES[::-1])[::-1]  # joint k carries links k..3
    expected = []
    for axis, mass in enumerate(carried.tolist()):
        one = load_case("one-dof", [f"robot.mass={mass!r}", f"admittance.variant=\"{variant}\"",
                                    *(f"impedance.{key}={GAINS[key][axis]!r}"
                                      for key in ("inertia", "damping", "stiffness")),
                                    f"position_controller.p={GAINS['p'][axis]!r}"])
        expected.extend(api.analyze(one).eigenvalues)
    found = np.sort_complex(np.asarray(result.eigenvalues))
    np.testing.assert_allclose(found, np.sort_complex(np.asarray(expected)), rtol=1e-7)
    assert result.passed
    # effective stiffness: K_d P / (K_d + P) per axis (basic), K_d (compensated, (18))
    k_d, p = np.array(GAINS["stiffness"]), np.array(GAINS["p"])
    want = k_d * p / (k_d + p) if variant == "basic" else k_d
    np.testing.assert_allclose(np.diag(np.atleast_2d(result.effective_stiffness)), want,
                               rtol=1e-6)


def test_init_position_task_on_a_five_joint_arm_writes_a_case_that_analyses(tmp_path):
    """arm6 with its last joint fixed: 5 joints, a 3-D task, 2 null-space joints. init writes
    a case that check judges (exit 0 or 1, not 2); its loaded equilibrium moves the tip as the
    effective stiffness says to first order (a second route: the nonlinear equilibrium against
    the linear compliance of the loop at rest; at init's 1 cm load they differ by 1.2 % of the
    offset, second order in it, so the test loads 1/100 of it and allows 0.2 %)."""
    from importlib import resources

    from fts_analyze.cli import app
    from typer.testing import CliRunner

    arm6 = resources.files("fts_analysis.case.presets").joinpath("arm6.urdf").read_text()
    fixed = '<joint name="wrist_3_joint" type="fixed">'
    (tmp_path / "arm5.urdf").write_text(arm6.replace('<joint name="wrist_3_joint" '
                                                     'type="revolute">', fixed))
    runner = CliRunner()
    case_file = tmp_path / "case.toml"
    made = runner.invoke(app, ["init", str(tmp_path / "arm5.urdf"), "--task", "position",
                               "-o", str(case_file)])
    assert made.exit_code == 0, made.output
    checked = runner.invoke(app, ["check", str(case_file)])
    assert checked.exit_code in (0, 1), checked.output
    case = load_case(str(case_file), ["load.force=[0.017, 0.0, 0.0]"])  # 0.1 mm: near-linear
    assert case.axes == ("x", "y", "z") and len(case.robot.q0) == 5
    result = api.analyze(case)
    assert "nullspace_stable" in {c.name for c in result.checks}
    force = np.asarray(case.load.force, dtype=float)
    offset = np.asarray(result.equilibrium["x"])  # x - x_0
    linear = np.linalg.solve(np.asarray(result.effective_stiffness), force)
    np.testing.assert_allclose(offset, linear, atol=0.002 * np.abs(linear).max())


def test_a_wrist_joint_that_only_turns_the_tip_is_a_null_space_joint(tmp_path):
    """arm6 whole (6 joints) on a position task: wrist_3_joint turns tool0 about its own origin,
    so its column of the position Jacobian is zero; it is not a finger to lock but a joint the
    null-space task holds (the tip's orientation is free): init writes a case check judges."""
    from importlib import resources

    from fts_analyze.cli import app
    from typer.testing import CliRunner

    arm6 = str(resources.files("fts_analysis.case.presets").joinpath("arm6.urdf"))
    case_file = tmp_path / "case.toml"
    runner = CliRunner()
    made = runner.invoke(app, ["init", arm6, "--task", "position", "-o", str(case_file)])
    assert made.exit_code == 0, made.output
    case = load_case(str(case_file))
    loop = api.closed_loop(case)
    kin = loop.model.kinematics(loop.q0)
    assert np.abs(kin.jacobian[:, -1]).max() < 1e-9  # wrist_3 does not move the tip's position
    assert np.abs(loop.model.frame_jacobian(loop.q0)[3:, -1]).max() > 0.5  # but turns it
    checked = runner.invoke(app, ["check", str(case_file)])
    assert checked.exit_code in (0, 1), checked.output
    assert "nullspace_stable" in checked.output
