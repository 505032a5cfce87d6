"""[uncertainty] and the robust checks: worst cases against closed forms and simulation."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

from fts_analysis.analysis.robust import robust_checks
from fts_analysis.analysis.run import analyze, robust_point
from fts_analysis.case.document import load_case
from fts_analysis.case.uncertainty import uncertain_parameters
from fts_analysis.loops.build import closed_loop, planar_loop
from fts_analysis.loops.plant import plant_model

runner = CliRunner()


def _check_json(*sets):
    args = ["check", "paper-L", "--json"]
    for s in sets:
        args += ["--set", s]
    out = runner.invoke(app, args)
    return out.exit_code, json.loads(out.stdout)


def phantom_drift(gain: float) -> np.ndarray:
    """The sensor reading (1 + gain) F_b: at rest F_b = -g_b(q) and the PD holds q = q_d
    (the plant is the model), so (24) settles where K_d (x_d - x_0) = -gain J_b^-T g_b(q_d)
    and x = x_d: a fixed point of the model's kinematics and base gravity alone, solved here by
    iteration (no loop, no Newton)."""
    loop = planar_loop(load_case("paper-L"))
    model, k = loop.model, loop.impedance.stiffness
    x = loop.x0.copy()
    for _ in range(200):
        q = model.inverse_kinematics(x, elbow="up")
        kin, dyn = model.terms(q, np.zeros(3))
        x = loop.x0 - gain * np.linalg.solve(k, np.linalg.solve(kin.base_jacobian.T,
                                                                  dyn.base_gravity))
    return x - loop.x0


def rest_drift(plant_sets) -> np.ndarray:
    """The unloaded drift of paper-L on a plant that differs from the model, from the rest
    equations alone (no loop, no Newton): the PD (25), whose gravity compensation is the
    model's, holds P (q_d - q) = g_plant(q) - g_model(q); the sensor reads
    F_b = -g_b,plant(q); (24) at rest settles where
    K_d (x_d - x_0) = J_b^-T(q_d) (g_b,model(q_d) - g_b,plant(q)). Solved by iteration."""
    case = load_case("paper-L", plant_sets)
    loop, plant = planar_loop(case), plant_model(case)
    model, k, zero = loop.model, loop.impedance.stiffness, np.zeros(3)
    x_d = loop.x0.copy()
    for _ in range(200):
        q_d = model.inverse_kinematics(x_d, elbow="up")
        q = q_d.copy()
        for _ in range(30):
            q = q_d - np.linalg.solve(loop.p, plant.dynamics(q, zero).gravity
                                      - model.dynamics(q, zero).gravity)
        kin, dyn = model.terms(q_d, zero)
        x_d = loop.x0 + np.linalg.solve(k, np.linalg.solve(
            kin.base_jacobian.T, dyn.base_gravity - plant.dynamics(q, zero).base_gravity))
    return model.kinematics(q).x - loop.x0


@pytest.mark.parametrize("sets, plant", [
    # link 3 (1 kg) within +-0.2 kg [uncertainty.masses, absolute]
    (["uncertainty.masses=[0.0, 0.0, 0.2]"],
     lambda v: [f"plant.link_masses=[1.0, 1.0, {1.0 + v['masses[2]']!r}]"]),
    # 0.5 kg at the tip, its centre of mass within +-0.1 m along the last link, +-0.05 across
    (["plant.payload=0.5", "uncertainty.payload_com=[0.1, 0.05]"],
     lambda v: ["plant.payload=0.5",
                f"plant.payload_com=[{v['payload_com[0]']!r}, {v['payload_com[1]']!r}]"]),
    # link 3's centre of mass within +-5 cm along and across it [uncertainty.com]
    (["uncertainty.com=[0.0, 0.0, 0.05]"],
     lambda v: [f"plant.com=[[0.0, 0.0], [0.0, 0.0], [{v['com[2][0]']!r}, {v['com[2][1]']!r}]]"]),
])
def test_mass_and_payload_offset_worst_drift_is_the_rest_equations(sets, plant):
    """robust_drift per axis, at the vertex it names, against rest_drift of that plant
    (to 1e-6 relative: both are exact equilibria); a bound (every vertex analysed)."""
    code, data = _check_json(*sets)
    assert code in (0, 1)
    robust = data["robust"]["robust_drift"]
    assert robust["method"] == "bound"
    for axis, entry in enumerate(robust["per_axis"]):
        expected = abs(rest_drift(plant(entry["values"]))[axis])
        assert entry["value"] == pytest.approx(expected, rel=1e-6, abs=1e-9)
    assert robust["worst"]["value"] > 1e-3  # the error moves the tip: the test can fail


def test_sensor_gain_worst_drift_is_the_phantom_force():
    """sensor_gain = 0.02: the worst drift per axis is the phantom 2 % of the arm's weight,
    5.886 mm in y (0.02 x 29.43 N / 100 N/m) and 0.0386 rad in phi (at the gain 2 % low)."""
    code, data = _check_json("uncertainty.sensor_gain=0.02", "requirements.max_drift=0.001")
    assert code == 1
    robust = data["robust"]["robust_drift"]
    assert robust["method"] == "bound"
    y, phi = robust["per_axis"][1], robust["per_axis"][2]
    assert y["value"] == pytest.approx(0.02 * 3 * 9.81 / 100.0, rel=1e-9)
    for entry, axis in ((y, 1), (phi, 2)):
        gain = entry["values"]["sensor_gain"]
        assert abs(gain) == pytest.approx(0.02)
        assert entry["value"] == pytest.approx(abs(phantom_drift(gain)[axis]), rel=1e-6)
    assert phi["value"] == pytest.approx(0.0386, abs=5e-4)
    checks = {c["name"]: c for c in data["checks"]}
    assert not checks["robust_drift"]["passed"] and checks["robust_stable"]["passed"]


def test_link_mass_uncertainty_fails_robust_drift_with_3_cm_in_y():
    code, data = _check_json("uncertainty.link_masses=0.1", "requirements.max_drift=0.01")
    assert code == 1
    checks = {c["name"]: c for c in data["checks"]}
    assert not checks["robust_drift"]["passed"]
    assert "robust_stable" in checks and "robust_requirements" in checks
    worst = data["robust"]["robust_drift"]["per_axis"][1]
    # all links 10 % light: the same plant as plant.link_masses = [0.9, 0.9, 0.9]
    assert worst["values"] == {f"link_masses[{i}]": pytest.approx(-0.1) for i in range(3)}
    plant = closed_loop(load_case("paper-L", ["plant.link_masses=[0.9, 0.9, 0.9]"]))
    z = plant.equilibrium(np.zeros(3))
    assert worst["value"] == pytest.approx(abs(plant.pose(z) - plant.x0)[1], rel=1e-6)
    assert worst["value"] == pytest.approx(0.0301, abs=2e-4)
    for entry in data["robust"].values():
        if isinstance(entry, dict):
            assert entry["evaluations"] >= 9 and entry["method"] in ("bound", "search")


def test_drift_curve_follows_the_model_sensitivity_to_first_order():
    """robust_drift's curve along the worst corner (every link 10 % light): its ends are the
    nominal (no drift) and the worst point; at 1/4 of the way (every link 2.5 % light) the
    drift is -2.5 times model_sensitivity's per +1 % (a second route: central differences of
    the nominal's equilibria at +-1 %), to 1 % on y and phi where the drift is large."""
    _, data = _check_json("uncertainty.link_masses=0.1", "requirements.max_drift=0.01")
    curve, worst = (data["robust"]["robust_drift"][k] for k in ("curve", "worst"))
    assert curve["fractions"] == [0.0, 0.25, 0.5, 0.75, 1.0] and curve["evaluations"] == 3
    drift = np.asarray(curve["drift"])
    np.testing.assert_allclose(drift[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(drift[-1], worst["drift"], rtol=1e-12)
    per_percent = np.asarray(data["model_sensitivity"]["mass"])
    np.testing.assert_allclose(drift[1, 1:], -2.5 * per_percent[1:], rtol=0.01)
    # phi bends away from its first-order line by 2 % at the corner (nonlinear equilibria)
    assert abs(drift[-1, 2] / (4 * drift[1, 2]) - 1) < 0.05


def test_zero_half_widths_are_the_nominal_alone():
    """uncertainty.com = 0 (a sweep's first point): no uncertain scalar, so the robust checks
    judge the nominal alone (it crashed Powell's search with no bounds before)."""
    code, data = _check_json("uncertainty.com=0.0", "uncertainty.sensor_gain=0.0")
    assert code == 0 and data["robust"]["parameters"] == []
    assert data["robust"]["robust_stable"]["evaluations"] == 1
    assert data["robust"]["robust_drift"]["worst"]["value"] == pytest.approx(0.0, abs=1e-12)


def test_no_uncertainty_no_robust_checks():
    result = analyze(load_case("paper-L"))
    assert not any(c.name.startswith("robust") for c in result.checks)
    assert "robust" not in (result.extra or {})


def test_robust_stable_worst_point_diverges_in_simulation():
    """Desired inertia 3 kg: the plant's coupling inertia grows with its mass (and its sag)
    until Lambda_d - J_b^-T Lambda_c is no longer definite. The search reports an unstable
    worst point; simulated from its equilibrium it diverges, while the nominal loop and a
    plant just inside (the worst mass share less 0.01) stay stable."""
    case = load_case("paper-L", ["impedance.inertia=[3.0, 3.0, 3.0]",
                                 "uncertainty.mass_scale=0.3"])
    checks, robust = robust_checks(case, robust_point, 3, search_evaluations=6)
    stable = next(c for c in checks if c.name == "robust_stable")
    assert not stable.passed
    share = robust["robust_stable"]["worst"]["values"]["mass_scale"]
    rate = robust["robust_stable"]["worst"]["value"]
    parameters = uncertain_parameters(case.document)
    inside = robust_point(case.document, parameters, (share - 0.01,), False)
    assert inside["stable"] and robust_point(case.document, parameters, (0.0,), False)["stable"]

    def growth(sets, horizon):
        loop = closed_loop(load_case("paper-L", ["impedance.inertia=[3.0, 3.0, 3.0]"] + sets))
        zeros = np.zeros(3)
        z_eq = loop.equilibrium(zeros)
        kick = np.zeros_like(z_eq)
        kick[-3:] = 1e-6  # a small set-point velocity
        run = solve_ivp(lambda t, z: loop.rhs(t, z, zeros), (0.0, horizon), z_eq + kick,
                        method="LSODA", rtol=1e-9, atol=1e-12)
        return np.max(np.abs(run.y[:, -1] - z_eq)) / 1e-6

    masses = [1.0 + share] * 3
    assert growth([f"plant.link_masses={masses}"], 12.0 / rate) > 1e3  # e^12 ~ 1.6e5
    assert growth([], 3.0) < 1.0


def test_one_dof_pd_gain_worst_case_is_the_polynomials():
    """uncertainty.pd_gain = 0.5 on the 1-DOF loop: robust_stable's worst real part is the
    largest over k' in [0.5, 1.5] of the characteristic polynomial's roots
    (tests/analysis/test_model_error.py), scanned on a fine grid."""
    case = load_case("one-dof", ["uncertainty.pd_gain=0.5"])
    checks, robust = robust_checks(case, robust_point, 1)
    m, imp, ctl = case.mass, case.impedance, case.controller

    def worst_root(k):
        pd = np.array([k * ctl.d, k * ctl.p])
        left = np.polymul(np.polyadd([m, 0.0, 0.0], pd),
                          np.polyadd([imp.inertia - m, imp.damping, imp.stiffness], pd))
        return np.roots(np.polysub(left, np.polymul(pd, pd))).real.max()

    scan = max(worst_root(k) for k in np.linspace(0.5, 1.5, 201))
    assert robust["robust_stable"]["worst"]["value"] == pytest.approx(scan, rel=1e-4)
    assert checks[0].passed


def test_robust_stable_judges_the_loop_as_it_runs():
    """At T = 2 ms the sampled loop is unstable (|z| 1.0055) while every continuous plant of
    the set is stable: robust_stable fails and names sampled_stable, as check does at the
    reported point analysed as a case of its own."""
    case = load_case("paper-L", ["implementation.sample_time=0.002",
                                 "uncertainty.mass_scale=0.1"])
    checks, robust = robust_checks(case, robust_point, 3, search_evaluations=2)
    stable = next(c for c in checks if c.name == "robust_stable")
    assert not stable.passed and "sampled_stable fails there" in stable.detail
    assert robust["robust_stable"]["worst"]["value"] < 0.0  # the continuous loop's
    share = robust["robust_stable"]["worst"]["values"]["mass_scale"]
    point = analyze(load_case("paper-L", ["implementation.sample_time=0.002",
                                          f"plant.link_masses={[1.0 + share] * 3}"]),
                    contacts=False)
    assert not next(c for c in point.checks if c.name == "sampled_stable").passed


def test_uncertain_delay_fails_where_the_delay_margin_ends():
    """Delay 15 +- 3 samples at 1 ms: check's own delay_margin says 17 samples is the largest
    stable delay, so the vertex at 18 is the sampled worst case (|z| > 1), and 12 is not."""
    case = load_case("paper-L", ["implementation.sample_time=0.001",
                                 "implementation.delay=15", "uncertainty.delay=3"])
    checks, robust = robust_checks(case, robust_point, 3, search_evaluations=1)
    assert not checks[0].passed
    sampled = robust["robust_stable"]["sampled"]
    assert sampled["worst"]["values"] == {"delay": 3.0} and sampled["worst"]["value"] > 1.0
    margin = analyze(load_case("paper-L", ["implementation.sample_time=0.001",
                                           "implementation.delay=15"]), contacts=False)
    largest = next(c for c in margin.checks if c.name == "delay_margin").values["largest"]
    assert 12 <= largest < 18
