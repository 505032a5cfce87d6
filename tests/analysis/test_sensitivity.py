"""model_sensitivity in every preset, against the first-order closed form of the phantom
force."""

import numpy as np
import pytest

from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import load_case, preset_names
from fts_analysis.loops.build import closed_loop


def first_order(loop):
    """The unloaded drift per 1 % error, linearized at rest (eps = 0.01):

    plant masses (1 + eps): the PD holds P (q_d - q) = eps g, so q = q_d - eps P^-1 g; the
    sensor reads -(1 + eps) g_b(q) against the model's g_b(q_d), a phantom wrench
    -eps g_b + eps G_b P^-1 g, which (24) turns into K_s (x_d - x_0) = J_b^-T (phantom):
    dx = K_s^-1 J_b^-T (-eps g_b + eps G_b P^-1 g) - eps J P^-1 g.
    sensor reading (1 + eps) F_b with q = q_d: dx = -eps K_s^-1 J_b^-T g_b.
    K_s is the stiffness term's slope at rest (K_d for (24))."""
    eps, q0 = 0.01, loop.q0
    kin, dyn = loop.model.terms(q0, np.zeros(loop.n))
    k_s = loop.admittance_stiffness_at_rest(kin.jacobian)
    g_b_slope = loop.model.base_gravity_jacobian(q0)
    joint = np.linalg.solve(loop.p, dyn.gravity)
    to_tip = np.linalg.solve(k_s, np.linalg.inv(kin.base_jacobian.T))
    mass = to_tip @ (-eps * dyn.base_gravity + eps * g_b_slope @ joint) - eps * kin.jacobian @ joint
    gain = -eps * to_tip @ dyn.base_gravity
    return mass, gain


@pytest.mark.parametrize("preset", preset_names())
def test_model_sensitivity_of_every_preset_is_the_phantom_force(preset):
    case = load_case(preset)
    sensitivity = analyze(case, contacts=False).extra["model_sensitivity"]
    mass, gain = first_order(closed_loop(case))
    scale = max(np.abs(mass).max(), np.abs(gain).max(), 1e-12)
    # central differences of the nonlinear equilibria: O(eps^2) from first order, measured
    # at most 6.3e-5 of the largest entry (paper-L); the 1-DOF case has no gravity: zeros
    np.testing.assert_allclose(sensitivity["mass"], mass, atol=5e-4 * scale)
    np.testing.assert_allclose(sensitivity["sensor_gain"], gain, atol=5e-4 * scale)
    assert len(sensitivity["mass"]) == len(sensitivity["axes"])


def test_paper_l_sensitivity_numbers():
    """paper-L: 1 % of the 29.43 N weight over K_y = 100 N/m is 2.943 mm in y."""
    sensitivity = analyze(load_case("paper-L"), contacts=False).extra["model_sensitivity"]
    assert sensitivity["sensor_gain"][1] == pytest.approx(-0.002943, rel=1e-6)
    assert sensitivity["sensor_gain"][2] == pytest.approx(0.0192, rel=1e-2)


def test_the_sensitivity_ignores_the_cases_own_plant_and_sensor():
    """It is quoted for the controller's model on an ideal plant and sensor: a [plant] PD-gain
    error or a miscalibrated [sensor] leaves it as it is (the same numbers, to round-off)."""
    ideal = analyze(load_case("paper-L"), contacts=False).extra["model_sensitivity"]
    for overrides in (["plant.pd_gain=0.5"], ["sensor.gain=0.02"]):
        other = analyze(load_case("paper-L", overrides), contacts=False).extra["model_sensitivity"]
        for key in ("mass", "sensor_gain"):
            np.testing.assert_allclose(other[key], ideal[key], rtol=1e-9, atol=1e-12)
