"""[sensor] gain, misalignment and bias: the sensor the plant has, against the one the
controller assumes, composed with any base."""

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.case.sections import PLANAR_TASK, SPATIAL_TASK
from fts_analysis.loops.build import closed_loop
from fts_analysis.loops.compliant import compliant_loop
from fts_analysis.loops.sensor import rotation_of


def settled_pose(loop, read) -> np.ndarray:
    """Where (24) settles on a rigid base with the plant = the model: the PD holds q = q_d,
    the sensor reads read(F_b) with F_b = -g_b(q), and K_d (x - x_0) = J_b^-T (read(F_b) + g_b)
    at q = f^-1(x): a fixed point of the model's kinematics alone, by plain iteration."""
    model, k = loop.model, loop.impedance.stiffness
    x = loop.x0.copy()
    for _ in range(200):
        q = model.inverse_kinematics(x, elbow="up")
        kin, dyn = model.terms(q, np.zeros(loop.n))
        phantom = read(-dyn.base_gravity) + dyn.base_gravity
        x = loop.x0 + np.linalg.solve(k, np.linalg.solve(kin.base_jacobian.T, phantom))
    return x - loop.x0


@pytest.mark.parametrize("sets, read", [
    (["sensor.bias=[0.5, -1.0, 0.2]"], lambda f: f + np.array([0.5, -1.0, 0.2])),
    (["sensor.misalignment=0.05"], lambda f: rotation_of(np.array([0.05]), PLANAR_TASK) @ f),
    (["sensor.gain=[0.01, -0.02, 0.03]"], lambda f: np.array([1.01, 0.98, 1.03]) * f),
])
def test_calibration_drift_is_the_phantom_wrench_fixed_point(sets, read):
    loop = closed_loop(load_case("paper-L", sets))
    assert loop.calibration is not None and loop.twin is None
    z = loop.equilibrium(np.zeros(3))
    np.testing.assert_allclose(loop.pose(z) - loop.x0, settled_pose(loop, read), atol=1e-9)


def test_calibration_alone_keeps_the_base_rigid_and_stiffness_makes_it_compliant():
    case = load_case("paper-L", ["sensor.gain=0.02"])
    assert compliant_loop(case, closed_loop(case)) is None
    case = load_case("paper-L", ["sensor.gain=0.02", "sensor.stiffness=[1e5, 1e5, 1e4]",
                                 "sensor.base_mass=1.0", "sensor.base_inertia=0.1"])
    loop = closed_loop(case)
    compliant = compliant_loop(case, loop)
    z = compliant.rest_state()
    spring = compliant.sensor_force(*compliant.split(z)[0:3:2])
    np.testing.assert_allclose(compliant.measured_wrench(z, np.zeros(3)), 1.02 * spring,
                               rtol=1e-12)


def test_spatial_misalignment_turns_force_and_moment_alike():
    r = rotation_of(np.array([0.0, 0.0, 0.3]), SPATIAL_TASK)
    f = np.array([1.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    c, s = np.cos(0.3), np.sin(0.3)
    np.testing.assert_allclose(r @ f, [c, -s, 0.0, 2 * s, 2 * c, 0.0], atol=1e-15)


def test_a_position_task_reads_three_force_rows_turned_by_a_rotation_vector():
    """task = "position": the calibration has one gain and bias per force row and three
    misalignment angles (the force turned in space); a gain list of three and a tilt about y
    are accepted, and the reading is (I + diag(g)) R^T F_b with R by Rodrigues (the spatial
    map's force block)."""
    from importlib import resources

    arm6 = resources.files("fts_analysis.case.presets").joinpath("arm6.urdf")
    sets = [f'robot.urdf="{arm6}"', 'robot.task="position"',
            "robot.q0=[0.0, -1.2, 1.5, -1.87, -1.5708, 0.0]",
            "impedance.inertia=[10.0, 10.0, 10.0]", "impedance.damping=[200.0, 200.0, 200.0]",
            "impedance.stiffness=[500.0, 500.0, 500.0]", "load.force=[10.0, 0.0, 0.0]",
            "sensor.gain=[0.01, 0.0, -0.02]", "sensor.misalignment=[0.0, 0.1, 0.0]"]
    loop = closed_loop(load_case("arm6", sets))
    f_b = np.array([1.0, -2.0, 3.0])
    spatial = rotation_of(np.array([0.0, 0.1, 0.0]), SPATIAL_TASK)[:3, :3]
    np.testing.assert_allclose(loop.calibration.read(f_b),
                               np.array([1.01, 1.0, 0.98]) * (spatial @ f_b), rtol=1e-14)
    c, s = np.cos(0.1), np.sin(0.1)
    np.testing.assert_allclose(spatial, [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]],
                               atol=1e-15)
