"""The fused URDF steps (fast/urdf.py) against the general CartesianLoop code, to 1e-12.

Every comparison runs the two routes on twin loops (same case, own Pinocchio data and warm
start) fed the same sequence of states, so that the inverse kinematics starts from the same
point in both; a cold start (no warm start) is checked too.
"""

import dataclasses

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.fast.urdf import damped_acceleration, fused_urdf
from fts_analysis.loops.cartesian import double_diagonalization_damping
from tests.models.test_urdf_arm import paper_case, planar_file  # noqa: F401 (fixture)

pytest.importorskip("pinocchio")
RTOL = 1e-12


def twins(case):
    fast = api.closed_loop(case)
    reference = dataclasses.replace(fast, fused_evaluation=False)
    assert fast.twin is not None and reference.twin is None
    return fast, reference


def close(got, want, scale=None):
    """|got - want| <= RTOL * (the larger of |want|'s largest entry and ``scale``)."""
    want = np.asarray(want)
    bound = RTOL * max(np.abs(want).max(), scale or 0.0, 1.0)
    assert np.abs(np.asarray(got) - want).max() <= bound, (got, want)


def random_states(loop, rng, count, spread=0.02):
    rest = loop.rest_state()
    scales = np.concatenate([np.full(loop.n, spread), np.full(loop.n, 5 * spread),
                             np.full(loop.m, spread / 2), np.full(loop.m, spread)])
    return [rest + scales * rng.normal(size=rest.size) for _ in range(count)]


def compare_steps(fast, reference, rng, count=12, cold=False):
    """Set-points to the inverse kinematics' tolerance, plant and admittance on the same inputs
    to 1e-12, the assembled right-hand side and F_b to 1e-8 (see ``close_rhs``). A redundant
    arm's set-points solve the null-space map of loops/setpoint.py too: Z^T (q_d - q0) = 0 and
    q_d' = J^# x_d' (J J^# = I, Z^T J^# = 0)."""
    f_scale = np.concatenate([np.full(3, 10.0), np.full(fast.m - 3, 1.0)])[:fast.m]
    mapping = reference.setpoint_map
    for z in random_states(fast, rng, count):
        f_ext = f_scale * rng.normal(size=fast.m)
        if cold:
            fast.model.workspace.solved = reference.model.workspace.solved = None
            fast.twin._last = None  # a redundant arm starts from its map's origin
        q, dq, x_d, dx_d = fast.split(z)
        (q_f, dq_f), (q_r, _) = fast.setpoints(x_d, dx_d), reference.setpoints(x_d, dx_d)
        # both solve f(q_d) = x_d to IK_TOLERANCE (1e-12), from the same warm start
        kin = reference.model.kinematics(q_f.copy())
        assert np.abs(kin.x - x_d).max() < 1e-12
        np.testing.assert_allclose(q_f, q_r, rtol=0, atol=1e-10)
        close(kin.jacobian @ dq_f, dx_d, scale=np.abs(dq_f).max())
        if mapping is not None:
            assert np.abs(mapping.posture_rows @ (q_f - mapping.q0)).max() < 1e-12
            close(mapping.posture_rows @ dq_f, np.zeros(fast.n - fast.m),
                  scale=np.abs(dq_f).max())
        for f in (f_ext, np.zeros(fast.m)):
            (ddq_f, fb_f), (ddq_r, fb_r) = (fast.plant(q, dq, q_f, dq_f, f),
                                            reference.plant(q, dq, q_f, dq_f, f))
            close(ddq_f, ddq_r), close(fb_f, fb_r)
            close(fast.admittance(x_d, dx_d, q_f, dq_f, fb_f),
                  reference.admittance(x_d, dx_d, q_f, dq_f, fb_f))
            close_rhs(fast.rhs(0.0, z, f), reference.rhs(0.0, z, f))
            close_rhs(fast.measured_wrench(z, f), reference.measured_wrench(z, f))


def close_rhs(got, want):
    """The whole right-hand side: the two routes' q_d differ within the inverse kinematics'
    tolerance (up to ~1e-12 rad), which the PD's P M^-1 (up to 1e8 1/s^2 on arm6's wrist)
    carries into q'': 1e-8 of the largest entry."""
    assert np.abs(got - want).max() <= 1e-8 * max(np.abs(want).max(), 1.0), (got, want)


@pytest.mark.parametrize("overrides", [
    [],
    ["admittance.variant=compensated"],
    ["admittance.variant=compensated", "admittance.solver=exact"],
    ["load.contact_frame=forearm_link", "load.contact_point=[0.0, 0.0, 0.2]"],
    ["robot.sensor_frame=base_link"],
])
def test_arm6_steps_match_the_general_loop(overrides):
    fast, reference = twins(load_case("arm6", overrides))
    compare_steps(fast, reference, np.random.default_rng(len(overrides)))
    compare_steps(fast, reference, np.random.default_rng(7), count=4, cold=True)


def test_given_joint_damping_and_a_planar_urdf_arm_match_the_general_loop(planar_file):  # noqa: F811
    _, urdf = paper_case(planar_file, "compensated")
    fast, reference = twins(urdf)
    compare_steps(fast, reference, np.random.default_rng(3))
    case = load_case("arm6", ["position_controller.d=[300.0, 300.0, 150.0, 30.0, 30.0, 15.0]"])
    fast, reference = twins(case)
    assert fast.d is not None
    compare_steps(fast, reference, np.random.default_rng(4), count=4)


def test_the_admittance_outside_the_set_point_cache_and_at_rest():
    fast, reference = twins(load_case("arm6"))
    rng = np.random.default_rng(9)
    for z in random_states(fast, rng, 4):
        q, dq, x_d, dx_d = fast.split(z)
        q_d = fast.q0 + 0.01 * rng.normal(size=fast.n)  # not the last set-point
        dq_d, f_b = rng.normal(size=fast.n), rng.normal(size=fast.m)
        close(fast.admittance(x_d, dx_d, q_d, dq_d, f_b),
              reference.admittance(x_d, dx_d, q_d, dq_d, f_b))
    rest = fast.rest_state()
    close(fast.rhs(0.0, rest, np.zeros(6)), np.zeros(rest.size), scale=1e3)


def test_the_right_hand_side_does_not_depend_on_the_last_set_point():
    """The inverse kinematics starts from the last set-point; q'' must not carry where it
    started (fused.PREDICTOR_TOLERANCE). At the general IK_TOLERANCE alone the spread over
    such histories was ~1.6e-10 of |q''| on arm6 (3e-6 of 1.9e4 1/s^2), now round-off."""
    loop = api.closed_loop(load_case("arm6"))
    rng = np.random.default_rng(11)
    n, m = loop.n, loop.m
    force = np.array([10.0, -5.0, 8.0, 0.5, 0.2, -0.3])
    for z in random_states(loop, rng, 3, spread=0.2):
        outputs = []
        for _ in range(12):
            before = z.copy()  # a neighbouring set-point, 1e-7..3e-5 m away, as LSODA asks
            before[2 * n:2 * n + m] += 10 ** rng.uniform(-7, -4.5) * rng.normal(size=m)
            loop.rhs(0.0, before, force)
            outputs.append(loop.rhs(0.0, z, force))
        outputs = np.array(outputs)
        spread = outputs.max(axis=0) - outputs.min(axis=0)
        assert spread.max() <= 1e-13 * np.abs(outputs).max(), spread.max()


def test_the_second_order_predictor_is_third_order_along_the_set_point_rate():
    """Along x(s) = f(q + s q'), q' = J^-1 x_d', the predictor left by a right-hand side misses
    f^-1(x(s)) by O(s^3) (halving s divides it by ~8), the first-order one by O(s^2) (~4)."""
    loop = api.closed_loop(load_case("arm6"))
    fused, arm = loop.twin, loop.model
    rng = np.random.default_rng(12)
    z = random_states(loop, rng, 1, spread=0.1)[0]
    n, m = loop.n, loop.m
    loop.rhs(0.0, z, np.zeros(m))
    pose = fused._last[0]
    dq = np.linalg.solve(pose.jacobian, z[2 * n + m:])
    misses = []
    for s in (4e-3, 2e-3, 1e-3):
        x = arm.kinematics(pose.q + s * dq).x
        second = fused._predictor(pose, x)
        first = pose.q + np.linalg.solve(pose.jacobian, x - pose.x)
        misses.append([np.abs(q - (pose.q + s * dq)).max() for q in (second, first)])
    misses = np.array(misses)
    ratios = misses[:-1] / misses[1:]
    assert np.all(ratios[:, 0] > 7.0) and np.all(ratios[:, 1] < 4.5), ratios
    assert np.all(misses[:, 0] < 0.05 * misses[:, 1]), misses


def test_the_damped_acceleration_by_one_generalized_eigenproblem():
    """M^-1 (tau + D e) against the general loop's D (double_diagonalization_damping)."""
    rng = np.random.default_rng(5)
    for n in (2, 3, 6, 7):
        root = rng.normal(size=(n, n))
        mass = root @ root.T + n * np.eye(n)
        p = np.diag(rng.uniform(10.0, 1e4, size=n))
        torque, rate_error = rng.normal(size=n), rng.normal(size=n)
        damping = double_diagonalization_damping(mass, p, 0.7)
        want = np.linalg.solve(mass, torque + damping @ rate_error)
        got = damped_acceleration(mass, p, 1.4, torque, rate_error)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())
        work = (np.empty((n, n), order="F"), np.empty((n, n), order="F"))
        for _ in range(2):  # the work arrays, overwritten, give the same bits each time
            np.testing.assert_array_equal(
                damped_acceleration(mass, p, 1.4, torque, rate_error, work), got)


def test_loops_the_fused_steps_do_not_cover_run_the_general_code():
    assert fused_urdf(api.closed_loop(load_case("paper-L"))) is None
    assert api.closed_loop(load_case("arm6", ["plant.mass_scale=1.1"])).twin is None


@pytest.mark.parametrize("overrides", [
    [],
    ["load.force=[5.0, -3.0, 10.0, 0.5, -0.2, 0.3]"],
    ["load.contact_frame=panda_link5", "load.contact_point=[0.0, 0.0, 0.1]"],
    ["admittance.variant=compensated"],
])
def test_the_redundant_panda_steps_match_the_general_loop(overrides):
    """panda (n = 7 > m = 6): the twin's set-points solve the null-space map of
    loops/setpoint.py (f(q_d) = x_d and Z^T (q_d - q0) = 0, q_d' = J^# x_d' with J J^# = I and
    Z^T J^# = 0), and its plant, admittance and right-hand side equal the general loop's."""
    fast, reference = twins(load_case("panda", overrides))
    compare_steps(fast, reference, np.random.default_rng(11 + len(overrides)))
    compare_steps(fast, reference, np.random.default_rng(7), count=3, cold=True)


def test_a_miscalibrated_sensor_on_the_panda_runs_the_fused_plant_alone():
    """No whole twin reads a miscalibrated sensor (CartesianLoop), but the fused plant
    (UrdfPlant) still serves the redundant arm: the plant and the right-hand side through it
    equal the general ones to 1e-12 (the same set-point code on both routes)."""
    fast = api.closed_loop(load_case("panda", ["sensor.gain=0.98"]))
    reference = dataclasses.replace(fast, fused_evaluation=False)
    assert fast.twin is None and reference.plant_twin is None
    assert type(fast.plant_twin).__name__ == "UrdfPlant"
    rng = np.random.default_rng(13)
    for z in random_states(fast, rng, 6):
        q, dq, x_d, dx_d = fast.split(z)
        q_d, dq_d = reference.setpoints(x_d, dx_d)
        f = np.array([10.0, 10.0, 10.0, 1.0, 1.0, 1.0]) * rng.normal(size=6)
        for got, want in zip(fast.plant(q, dq, q_d, dq_d, f), reference.plant(q, dq, q_d, dq_d, f)):
            close(got, want)
        close(fast.rhs(0.0, z, f), reference.rhs(0.0, z, f))


def test_a_redundant_set_point_the_last_root_cannot_reach_starts_from_the_origin():
    """Both routes: where Newton from the last root does not converge (here a last root of NaN,
    as a run that left every bound leaves it), the map starts again from q0's root, and finds
    the set-point a fresh map finds (a diverged run's rest state was refused before)."""
    fast, reference = twins(load_case("panda"))
    x_d = fast.x0 + np.array([0.02, -0.01, 0.015, 0.05, -0.02, 0.03])
    fresh = api.closed_loop(load_case("panda")).setpoints(x_d, np.zeros(6))[0]
    fast.twin._last = (fast.twin._pose(np.full(fast.n, np.nan)), np.zeros(fast.n))
    mapping = reference.setpoint_map
    mapping._last = (np.full(fast.n, np.nan), x_d, mapping.origin[2])
    for loop in (fast, reference):
        np.testing.assert_allclose(loop.setpoints(x_d, np.zeros(6))[0], fresh, rtol=0, atol=1e-10)
