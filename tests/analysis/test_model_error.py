"""A plant unlike the controller's model: an unmodelled payload, other masses."""

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.loops.build import planar_loop
from fts_analysis.loops.one_dof import one_dof_loop

runner = CliRunner()
PAYLOAD, G = 0.5, 9.81


@pytest.fixture(scope="module")
def payload_result():
    return api.analyze(load_case("paper-L", [f"plant.payload={PAYLOAD}"])).extra["model_error"]


def test_unmodelled_payload_drift_in_closed_form(payload_result):
    """Force balance: the sensor feels the payload's weight, which (24) cannot tell from a
    contact; F_b + g_b(q_d) = -m_p g e_y exactly, so K_d (x_d - x_0) = (0, -m_p g, m) and
    x_d drifts by -m_p g / K_y in y, not at all in x."""
    setpoint = payload_result["setpoint_drift"]
    assert setpoint[0] == pytest.approx(0.0, abs=1e-12)
    assert setpoint[1] == pytest.approx(-PAYLOAD * G / 100.0, rel=1e-12)
    # the arm itself sags by the series compliance (K_d^-1 + J P^-1 J^T) to first order
    nominal = planar_loop(load_case("paper-L"))
    jac = nominal.model.kinematics(nominal.q0).jacobian
    weight = np.array([0.0, -PAYLOAD * G, 0.0])
    series = (np.linalg.inv(nominal.impedance.stiffness)
              + jac @ np.linalg.solve(nominal.p, jac.T)) @ weight
    assert payload_result["drift"][1] == pytest.approx(series[1], rel=2e-3)  # measured 8e-4
    assert payload_result["stable"]


def test_payload_plant_equals_the_nominal_loop_under_the_weight_as_a_tip_force(payload_result):
    """Second route: the payload as mass in a Pinocchio plant vs its weight as an external
    force on PlanarArm; statically they are the same."""
    nominal = planar_loop(load_case("paper-L"))
    z = nominal.equilibrium(np.array([0.0, -PAYLOAD * G, 0.0]))
    np.testing.assert_allclose(payload_result["drift"], nominal.pose(z) - nominal.x0, atol=1e-9)


def test_plant_equal_to_the_model_changes_nothing():
    case = load_case("paper-L", ["plant.link_masses=[1.0, 1.0, 1.0]"])
    values = api.analyze(case).extra["model_error"]
    np.testing.assert_allclose(values["drift"], 0.0, atol=1e-10)
    nominal = api.analyze(load_case("paper-L"))
    assert values["max_real_eig"] == pytest.approx(nominal.eigenvalues.real.max(), rel=1e-5)


@pytest.mark.parametrize("plant_mass", [0.5, 3.0, 6.0])
def test_one_dof_plant_mass_against_the_characteristic_polynomial(plant_mass):
    """(M_p s^2 + D s + P)((M_d - M) s^2 + (D_d + D) s + K + P) - (D s + P)^2: the plant's
    mass M_p in the plant, the model's M in the admittance (13)."""
    case = load_case("one-dof", [f"plant.mass={plant_mass}"])
    m, imp, ctl = case.mass, case.impedance, case.controller
    left = np.polymul([plant_mass, ctl.d, ctl.p],
                      [imp.inertia - m, imp.damping + ctl.d, imp.stiffness + ctl.p])
    roots = np.roots(np.polysub(left, np.polymul([ctl.d, ctl.p], [ctl.d, ctl.p])))
    loop = one_dof_loop(case)
    a, _ = loop.linearize(loop.rest_state(), np.zeros(1))
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a)), np.sort_complex(roots),
                               rtol=1e-6)
    values = api.analyze(case).extra["model_error"]
    assert values["max_real_eig"] == pytest.approx(roots.real.max(), rel=1e-6)


def test_simulation_runs_on_the_plant_and_check_reports_it(tmp_path):
    out = runner.invoke(app, ["check", "paper-L", "--set", "plant.payload=0.5"])
    assert out.exit_code == 0 and "plant_stable" in out.stdout
    run = api.simulate(load_case("paper-L", ["plant.payload=0.5", "load.force=[0.0, 0.0, 0.0]",
                                             "load.duration=12.0"]))
    drift = api.analyze(load_case("paper-L", ["plant.payload=0.5"])).extra["model_error"]
    np.testing.assert_allclose(run.final_offset, drift["drift"], atol=2e-5)
    report = tmp_path / "payload.html"
    assert runner.invoke(app, ["report", "paper-L", "--set", "plant.payload=0.5", "-o",
                               str(report)]).exit_code == 0
    assert "Model error: the plant as it is" in report.read_text()


def test_arm6_payload_and_mass_scale():
    """Every unmodelled kilogram weighs on the sensor: 1 kg payload plus 10% of the whole
    robot above the sensor plate; (24) turns the weight into -dm g / K_z in z."""
    case = load_case("arm6", ["plant.payload=1.0", "plant.mass_scale=1.1"])
    loop = api.closed_loop(case)
    model = loop.model.model
    total = sum(model.inertias[i].mass for i in range(1, model.njoints))
    error = api.analyze(case).extra["model_error"]
    unmodelled = 1.0 + 0.1 * total
    assert error["stable"]
    assert error["setpoint_drift"][2] == pytest.approx(-unmodelled * G / 500.0, rel=1e-9)


@pytest.mark.parametrize(("preset", "override", "message"), [
    ("paper-L", "plant.link_masses=[1.0, 1.0]", "case key 'plant.link_masses' has 2 entries"),
    ("paper-L", "plant.payload=-1.0", "case key 'plant.payload'"),
    ("one-dof", "plant.mass=0", "case key 'plant.mass'"),
    ("arm6", "plant.mass_scale=0", "case key 'plant.mass_scale'"),
])
def test_bad_plant_sections_exit_2(preset, override, message):
    out = runner.invoke(app, ["analyze", preset, "--set", override])
    assert out.exit_code == 2 and message in out.stderr


@pytest.mark.parametrize("pd_gain", [-0.5, 0.3])
def test_one_dof_pd_gain_error_against_the_characteristic_polynomial(pd_gain):
    """plant.pd_gain k: the actuator applies (1 + k)(P e + D e') and the sensor reads its
    reaction, so with k' = 1 + k: (M s^2 + k'(D s + P))((M_d - M) s^2 + D_d s + K + k'(D s + P))
    - k'^2 (D s + P)^2 (k = 0 is the characteristic polynomial above with M_p = M)."""
    case = load_case("one-dof", [f"plant.pd_gain={pd_gain}"])
    m, imp, ctl = case.mass, case.impedance, case.controller
    k = 1.0 + pd_gain
    pd = np.array([k * ctl.d, k * ctl.p])
    left = np.polymul(np.polyadd([m, 0.0, 0.0], pd),
                      np.polyadd([imp.inertia - m, imp.damping, imp.stiffness], pd))
    roots = np.roots(np.polysub(left, np.polymul(pd, pd)))
    values = api.analyze(case).extra["model_error"]
    assert values["max_real_eig"] == pytest.approx(roots.real.max(), rel=1e-6)
    np.testing.assert_allclose(values["drift"], 0.0, atol=1e-12)  # no gravity, no drift
