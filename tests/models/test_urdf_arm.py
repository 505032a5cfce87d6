"""Robots from URDF through Pinocchio: against PlanarArm, a momentum balance, finite differences."""

import json
from pathlib import Path

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.case.sections import Contact, FrameContact
from fts_analysis.models import PlanarArm
from fts_analysis.models.planar_urdf import planar_urdf
from fts_analysis.models.urdf_arm import load_urdf_arm
from tests.cli_runs import run_with_overrides

pin = pytest.importorskip("pinocchio")
runner = CliRunner()
ARM6 = Path(__file__).parents[2] / "fts_analysis" / "case" / "presets" / "arm6.urdf"
Q0 = np.array([0.0, -1.2, 1.5, -1.87, -1.5708, 0.0])
LENGTHS, MASSES, INERTIAS = [0.5, 0.5, 0.5], [1.0, 1.2, 0.8], [0.01, 0.02, 0.005]
PAPER_Q0 = [0.7853981633974483, -1.5707963267948966, 0.7853981633974483]


@pytest.fixture(scope="module")
def planar_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "planar3.urdf"
    path.write_text(planar_urdf(LENGTHS, MASSES, INERTIAS))
    return path


def test_planar_urdf_matches_planar_arm_term_by_term(planar_file):
    urdf = load_urdf_arm(str(planar_file), "base_link", "tip", PAPER_Q0, (0.0, -9.81, 0.0),
                         task="planar")
    arm = PlanarArm(LENGTHS, MASSES, 9.81, INERTIAS)
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = np.array(PAPER_Q0) + 0.5 * rng.normal(size=3)
        dq, ddq, force = rng.normal(size=(3, 3))
        (kin_u, dyn_u), (kin_p, dyn_p) = urdf.terms(q, dq), arm.terms(q, dq)
        for name in ("mass", "coupling", "bias", "base_bias", "gravity", "base_gravity"):
            np.testing.assert_allclose(getattr(dyn_u, name), getattr(dyn_p, name), atol=1e-9,
                                       err_msg=name)
        for name in ("x", "jacobian", "base_jacobian", "jdot_qdot"):
            np.testing.assert_allclose(getattr(kin_u, name), getattr(kin_p, name), atol=1e-9,
                                       err_msg=name)
        np.testing.assert_allclose(urdf.base_gravity_jacobian(q), arm.base_gravity_jacobian(q),
                                   atol=1e-9)
        np.testing.assert_allclose(urdf.base_wrench(q, dq, ddq, force),
                                   arm.base_wrench(q, dq, ddq, force), atol=1e-9)
        on_link = urdf.external_torques(q, force, FrameContact("link2", (0.25, 0.0, 0.0)))
        expected = arm.external_torques(q, force, Contact(2, 0.25))
        for got, want in zip(on_link, expected):
            np.testing.assert_allclose(got, want, atol=1e-12)
        np.testing.assert_allclose(urdf.kinematics(urdf.inverse_kinematics(kin_p.x, q + 0.05)).x,
                                   kin_p.x, atol=1e-10)


def paper_case(planar_file, variant):
    doc_overrides = [f"admittance.variant={variant}",
                     f"robot.link_masses={MASSES!r}", f"robot.link_inertias={INERTIAS!r}"]
    planar = load_case("paper-L", doc_overrides)
    import copy

    from fts_analysis.case.document import build_case
    from fts_analysis.case.schema import validate_document

    doc = copy.deepcopy(planar.document)
    doc.pop("sources", None)
    doc["kind"] = "urdf"
    doc["robot"] = {"urdf": str(planar_file), "base_link": "base_link", "end_effector": "tip",
                    "q0": PAPER_Q0, "task": "planar", "gravity": [0.0, -9.81, 0.0]}
    return planar, build_case(validate_document(doc))


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_planar_urdf_gives_the_paper_arms_eigenvalues_and_step_response(planar_file, variant):
    planar, urdf = paper_case(planar_file, variant)
    eig_p, eig_u = (np.sort_complex(api.analyze(c).eigenvalues) for c in (planar, urdf))
    np.testing.assert_allclose(eig_u, eig_p, rtol=1e-8)
    run_p, run_u = api.simulate(planar), api.simulate(urdf)
    assert run_u.success and run_p.success
    # both integrate to rtol 1e-7 / atol 1e-10: the two trajectories agree to ~1e-8
    np.testing.assert_allclose(run_u.pose - run_u.x0, run_p.pose - run_p.x0, atol=2e-8)
    np.testing.assert_allclose(run_u.base_wrench, run_p.base_wrench, atol=1e-5)


@pytest.fixture(scope="module")
def arm6():
    return load_urdf_arm(str(ARM6), "base_link", "tool0", Q0, (0.0, 0.0, -9.81), "spatial",
                         "ft_sensor")


def momentum_balance(model, root, q, dq, ddq, wrench_at, point, sensor_origin, gravity,
                     h=1e-4):
    """F_b from Newton-Euler for the whole arm: external + weights - rate of momentum.

    Momenta come from central differences of the bodies' placements (forward kinematics
    only, no dynamics algorithm), about the sensor origin, in base axes.
    """
    data = model.createData()

    def bodies(t):
        pin.forwardKinematics(model, data, np.r_[root, q + t * dq + t * t / 2 * ddq])
        out = []
        for i in range(1, model.njoints):
            inertia, placement = model.inertias[i], data.oMi[i]
            out.append((inertia.mass, placement.rotation @ inertia.lever + placement.translation,
                        placement.rotation.copy(), inertia.inertia.copy()))
        return out

    def momentum(t):
        ahead, behind = bodies(t + h), bodies(t - h)
        linear, angular = np.zeros(3), np.zeros(3)
        for (m, c1, r1, i_body), (_, c0, r0, _), (_, c, r, _) in zip(ahead, behind, bodies(t)):
            velocity = (c1 - c0) / (2 * h)
            spin = (r1 - r0) / (2 * h) @ r.T
            omega = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
            linear += m * velocity
            angular += np.cross(c - sensor_origin, m * velocity) + r @ i_body @ r.T @ omega
        return linear, angular

    (l_up, a_up), (l_down, a_down) = momentum(h), momentum(-h)
    force_rate, moment_rate = (l_up - l_down) / (2 * h), (a_up - a_down) / (2 * h)
    weight, weight_moment = np.zeros(3), np.zeros(3)
    for m, c, _, _ in bodies(0.0):
        weight += m * gravity
        weight_moment += np.cross(c - sensor_origin, m * gravity)
    f_ext, m_ext = wrench_at[:3], wrench_at[3:]
    force = f_ext + weight - force_rate
    moment = np.cross(point - sensor_origin, f_ext) + m_ext + weight_moment - moment_rate
    return np.concatenate([force, moment])


def test_arm6_base_wrench_passes_a_newton_euler_momentum_balance(arm6):
    root, model = arm6.root_placement, arm6.model
    data = model.createData()
    rng = np.random.default_rng(8)
    for _ in range(5):
        q = Q0 + 0.3 * rng.normal(size=6)
        dq, ddq = rng.normal(size=(2, 6))
        wrench = rng.normal(size=6)
        contact = FrameContact("forearm_link", (0.0, 0.0, 0.2))
        pin.framesForwardKinematics(model, data, np.r_[root, q])
        frame = data.oMf[model.getFrameId("forearm_link")]
        point = frame.translation + frame.rotation @ np.array(contact.point)
        sensor = data.oMf[model.getFrameId("ft_sensor")]
        expected = momentum_balance(model, root, q, dq, ddq, wrench, point, sensor.translation,
                                    np.array([0.0, 0.0, -9.81]))
        got = arm6.base_wrench(q, dq, ddq, wrench, contact)
        # the sensor's axes are the base's: no rotation between them in arm6.urdf
        np.testing.assert_allclose(sensor.rotation, np.eye(3), atol=1e-15)
        # central differences with h = 1e-4 on accelerations of O(10): error ~1e-6 N
        np.testing.assert_allclose(got, expected, atol=1e-5, rtol=1e-7)


def test_arm6_jacobians_match_finite_differences(arm6):
    rng = np.random.default_rng(9)
    h = 1e-6
    for _ in range(4):
        q, dq = Q0 + 0.3 * rng.normal(size=6), rng.normal(size=6)
        kin = arm6.kinematics(q, dq)
        numeric = np.column_stack([(arm6.kinematics(q + h * e).x - arm6.kinematics(q - h * e).x)
                                   / (2 * h) for e in np.eye(6)])
        np.testing.assert_allclose(kin.jacobian, numeric, atol=1e-8)
        jdot = (arm6.kinematics(q + h * dq).jacobian
                - arm6.kinematics(q - h * dq).jacobian) / (2 * h)
        np.testing.assert_allclose(kin.jdot_qdot, jdot @ dq, atol=1e-6)
        # J_b: moving the sensor (root) by a twist moves x as J_b says
        twist = rng.normal(size=6)
        moved = _x_with_root_moved(arm6, q, h * twist)
        back = _x_with_root_moved(arm6, q, -h * twist)
        np.testing.assert_allclose(kin.base_jacobian @ twist, (moved - back) / (2 * h), atol=1e-7)


def _x_with_root_moved(arm, q, sensor_twist):
    """x = f(q) with the sensor frame displaced by exp(twist) in its own axes."""
    model = arm.model
    data = model.createData()
    root = pin.XYZQUATToSE3(arm.root_placement)
    sensor = model.frames[model.getFrameId("ft_sensor")].placement
    moved = root * sensor * pin.exp6(pin.Motion(sensor_twist)) * sensor.inverse()
    pin.framesForwardKinematics(model, data, np.r_[pin.SE3ToXYZQUAT(moved), q])
    placement = data.oMf[arm.end_effector]
    relative = placement.rotation @ arm.rotation_ref_t
    return np.r_[placement.translation, pin.log3(relative)]


def test_arm6_preset_analyze_simulate_report(tmp_path):
    out = runner.invoke(app, ["check", "arm6", "--json"])
    assert out.exit_code == 0, out.output
    result = json.loads(out.stdout)
    assert result["passed"] and len(result["eigenvalues"]) == 24
    # the desired impedance poles (19): -5 (double) per translation, -7.07 per rotation
    eig = np.array([complex(*e) for e in result["eigenvalues"]])
    for pole in (-5.0, -7.0711):
        assert np.min(np.abs(eig - pole)) < 0.3
    csv = tmp_path / "arm6.csv"
    out = runner.invoke(app, ["simulate", "arm6", "--csv", str(csv), "--json"])
    assert out.exit_code == 0, out.output
    run = json.loads(out.stdout)
    assert run["final_offset"][0] == pytest.approx(5.0 / 500.0 * (1 + 500 / 2e4), rel=0.05)
    header = csv.read_text().splitlines()[0].split(",")
    assert header == ["t", "q1", "q2", "q3", "q4", "q5", "q6", "x", "y", "z", "rx", "ry", "rz",
                      "x_d", "y_d", "z_d", "rx_d", "ry_d", "rz_d", "fb_x", "fb_y", "fb_z",
                      "fb_mx", "fb_my", "fb_mz"]
    report = tmp_path / "arm6.html"
    out = runner.invoke(app, ["report", "arm6", "-o", str(report)])
    assert out.exit_code == 0, out.output
    assert "rz" in report.read_text()


def test_a_force_at_the_elbow_is_felt_at_the_base_and_moves_the_arm():
    case = load_case("arm6", ["load.contact_frame=forearm_link",
                              "load.force=[0.0, 0.0, -20.0, 0.0, 0.0, 0.0]"])
    run = api.simulate(case)
    assert run.success
    rest = api.simulate(load_case("arm6", ["load.force=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
                                           "load.duration=0.01"]))
    # once the arm settles (slowest pole -4.8 1/s, 3 s) the sensor carries the 20 N push on
    # top of the arm's weight; during the transient the inertial reaction -M_c q'' adds to it
    change = run.base_wrench[-1, :3] - rest.base_wrench[0, :3]
    np.testing.assert_allclose(change, [0.0, 0.0, -20.0], atol=0.05)
    offset = run.final_offset
    assert 1e-3 < np.linalg.norm(offset[:3]) < 0.2  # compliant, bounded
    assert np.all(np.abs(run.pose - run.x0).max(axis=0) < 0.5)


def test_arm6_sweep_runs():
    out = runner.invoke(app, ["sweep", "arm6", "--grid", "impedance.inertia[0]=5:25:3", "--json",
                              "--quiet", "--jobs", "1"])
    assert out.exit_code == 0, out.output
    summary = json.loads(out.stdout)
    assert summary["columns"][-7:] == [f"effective_stiffness_{a}" for a in
                                       ("x", "y", "z", "rx", "ry", "rz")] + ["verdict"]
    stable = [row[1] for row in summary["rows"]]
    assert stable == [0.0, 1.0, 1.0]  # 5 kg is below the arm's effective inertia (~10.5 kg)


@pytest.mark.parametrize(("overrides", "message"), [
    (["robot.urdf=missing.urdf"], "case key 'robot.urdf'"),
    (['robot.end_effector="hand"'], "case key 'robot.end_effector' = 'hand': no such link"),
    (['robot.base_link="nope"'], "case key 'robot.base_link' = 'nope': no such link"),
    (['robot.sensor_frame="nope"'], "case key 'robot.sensor_frame' = 'nope'"),
    (['robot.base_link="forearm_link"'], "not rigidly attached to the URDF's root link"),
    (["load.contact_frame=hand"], "case key 'load.contact_frame' = 'hand'"),
    (["robot.task=planar", "robot.q0=[0.0, -1.2, 1.5]", "impedance.inertia=[20.0, 20.0, 1.0]",
      "impedance.damping=[200.0, 200.0, 14.0]", "impedance.stiffness=[500.0, 500.0, 50.0]",
      "position_controller.p=[2e4, 2e4, 1e4]", "load.force=[1.0, 0.0, 0.0]"],
     "'robot.q0' has 3 entries; expected 6, one per joint (shoulder_pan_joint"),
    (["impedance.inertia=[20.0, 20.0, 20.0]"], "expected 6x6"),
])
def test_bad_urdf_cases_exit_2(overrides, message):
    out = run_with_overrides("analyze", "arm6", overrides)
    assert out.exit_code == 2, out.output
    assert message in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
