"""The fused 3-link loop (fast/planar3.py) against the general CartesianLoop.

The general code (``fused_evaluation=False``) is the reference: every fused evaluation must
equal it to 1e-12 of each output's size on random states and loads, for every configuration
the fused code covers; whole simulations must agree to the integration tolerance.
"""

import dataclasses
import zlib

import numpy as np
import pytest

from fts_analysis.api import closed_loop
from fts_analysis.case.document import load_case
from fts_analysis.case.sections import Contact
from fts_analysis.errors import ConfigurationError
from fts_analysis.models.planar_arm import PlanarArm
from fts_analysis.simulation import continuous as sim

RTOL = 1e-12
SCALES = np.r_[[0.1] * 3, [1.0] * 3, [0.05] * 3, [0.3] * 3]  # q, q', x_d, x_d' spread


def _paper(*overrides):
    return closed_loop(load_case("paper-L", list(overrides)))


def _variants():
    base = _paper()
    imp = base.impedance
    full = dataclasses.replace(imp, stiffness=imp.stiffness + 5.0 * np.ones((3, 3)),
                               inertia=imp.inertia + 0.3 * np.ones((3, 3)),
                               damping=imp.damping + np.ones((3, 3)))
    return {
        "basic (24)": base,
        "compensated (28)": _paper("admittance.variant=compensated"),
        "paper-H (28)": closed_loop(load_case("paper-H", ["admittance.variant=compensated"])),
        "contact on link 2": dataclasses.replace(base, contact=Contact(2, 0.3)),
        "contact on link 1 (28)": dataclasses.replace(base, contact=Contact(1, 0.5),
                                                      variant="compensated"),
        "given D": dataclasses.replace(base, d=np.array([[30.0, 2, 1], [2, 20, 3], [1, 3, 10]])),
        "full P": dataclasses.replace(base, p=np.array([[3000.0, 200, 100], [200, 2000, 300],
                                                        [100, 300, 1000]])),
        "full impedance (28)": dataclasses.replace(base, impedance=full, variant="compensated"),
        "elbow down": closed_loop(load_case("paper-L", ["robot.q0=[0.3, 1.2, -0.5]",
                                                        "robot.elbow=down"])),
        "inertias and gravity": closed_loop(load_case("paper-L", [
            "robot.link_inertias=[0.01, 0.02, 0.005]", "robot.gravity=3.7",
            "robot.link_lengths=[0.4, 0.6, 0.3]", "robot.link_masses=[2.0, 1.0, 0.5]"])),
    }


VARIANTS = _variants()


def _close(fused, general):
    fused, general = np.asarray(fused), np.asarray(general)
    np.testing.assert_allclose(fused, general, rtol=RTOL,
                               atol=RTOL * max(np.abs(general).max(), 1e-300))


@pytest.mark.parametrize("name", list(VARIANTS))
def test_every_fused_evaluation_equals_the_general_loop(name):
    loop = VARIANTS[name]
    general = dataclasses.replace(loop, fused_evaluation=False)
    assert loop.twin is not None and general.twin is None
    rng = np.random.default_rng(zlib.crc32(name.encode()))  # the same seed in every process
    rest = loop.rest_state()
    for _ in range(60):
        z = rest + rng.normal(size=12) * SCALES
        f = rng.normal(size=3) * np.array([5.0, 5.0, 1.0])
        q, dq, x_d, dx_d = loop.split(z)
        _close(loop.rhs(0.0, z, f), general.rhs(0.0, z, f))
        _close(loop.measured_wrench(z, f), general.measured_wrench(z, f))
        q_d, dq_d = general.setpoints(x_d, dx_d)
        for fused, exact in zip(loop.setpoints(x_d, dx_d), (q_d, dq_d)):
            _close(fused, exact)
        ddq, f_b = general.plant(q, dq, q_d, dq_d, f)
        for fused, exact in zip(loop.plant(q, dq, q_d, dq_d, f), (ddq, f_b)):
            _close(fused, exact)
        _close(loop.admittance(x_d, dx_d, q_d, dq_d, f_b),
               general.admittance(x_d, dx_d, q_d, dq_d, f_b))
        _close(loop.joint_torque(q, dq, q_d, dq_d), general.joint_torque(q, dq, q_d, dq_d))
        # the sampled plant's routes: the plant at a fixed state (under two set-points, as
        # a sampled controller reads it), its pose, and q'' under a held set-point
        plant_at, pose = loop.plant_at(q, dq)
        general_at, general_pose = general.plant_at(q, dq)
        _close(pose, general_pose)
        for target in ((q_d, dq_d), (q_d + 0.01, 0.5 * dq_d)):
            for fused, exact in zip(plant_at(*target, f), general.plant(q, dq, *target, f)):
                _close(fused, exact)
            _close(general_at(*target, f)[1], general.plant(q, dq, *target, f)[1])
        _close(loop.held_accelerations(q_d, dq_d, f)(z[:6]), ddq)
        _close(general.held_accelerations(q_d, dq_d, f)(z[:6]), ddq)
    zero = np.zeros(3)  # no load: the general code skips the external torques
    _close(loop.rhs(0.0, rest + 0.01, zero), general.rhs(0.0, rest + 0.01, zero))
    q, dq = rest[:3] + 0.01, rest[3:6] + 0.01
    _close(loop.held_accelerations(rest[:3], rest[3:6], zero)(rest[:6] + 0.01),
           general.plant(q, dq, rest[:3], rest[3:6], zero)[0])


@pytest.mark.parametrize("name", ["basic (24)", "contact on link 2", "contact on link 1 (28)",
                                  "given D", "full P", "inertias and gravity"])
def test_sampled_outputs_equal_the_general_loop(name):
    """The batched outputs (fast/planar3_batch.py) and the per-sample fused route, against
    the general loop's pose, setpoint and measured_wrench per sample (1e-12 of each column)."""
    from fts_analysis.fast.planar3_batch import batched_outputs

    loop = VARIANTS[name]
    general = dataclasses.replace(loop, fused_evaluation=False)
    rng = np.random.default_rng(5)
    states = loop.rest_state() + rng.normal(size=(40, 12)) * SCALES
    forces = np.repeat(rng.normal(size=(1, 3)), 40, axis=0)
    forces[:7] = 0.0
    expected = (np.array([general.pose(z) for z in states]),
                np.array([general.setpoint(z) for z in states]),
                np.array([general.measured_wrench(z, f) for z, f in zip(states, forces)]))
    batched = batched_outputs(loop.twin, states, forces)
    assert batched is not None
    for outputs in (batched, loop.twin.sample_outputs(states, forces)):
        for got, want in zip(outputs, expected):
            error = np.abs(got - want) / np.maximum(np.abs(want).max(axis=0), 1e-300)
            assert error.max() <= RTOL, f"{error.max():.3g} of the column's size"


def test_sampled_outputs_out_of_reach_raise_the_general_error():
    loop = VARIANTS["basic (24)"]
    general = dataclasses.replace(loop, fused_evaluation=False)
    states = np.tile(loop.rest_state(), (5, 1))
    states[3, 6:9] = [2.0, 0.0, 0.0]
    forces = np.zeros((5, 3))
    with pytest.raises(ConfigurationError) as expected:
        sim._sample_outputs(general, states, forces)
    with pytest.raises(ConfigurationError) as fused:
        sim._sample_outputs(loop, states, forces)
    assert str(fused.value) == str(expected.value)


def test_configurations_outside_the_fused_code_run_the_general_loop():
    assert _paper("admittance.variant=compensated", "admittance.solver=exact").twin is None
    assert _paper("plant.payload=0.2").twin is None  # the plant is Pinocchio's model
    four = closed_loop(load_case("paper-L", ["robot.link_lengths=[0.4, 0.4, 0.4, 0.3]",
                                             "robot.link_masses=[1, 1, 1, 1]",
                                             "robot.q0=[0.7, -1.2, 0.6, 0.3]",
                                             "position_controller.p=[3000, 3000, 3000, 3000]"]))
    assert four.twin is None
    base = _paper()
    assert dataclasses.replace(base, contact=Contact(4, 0.1)).twin is None
    asymmetric = base.p.copy()
    asymmetric[0, 1] = 1.0
    assert dataclasses.replace(base, p=asymmetric).twin is None
    assert isinstance(base.model, PlanarArm) and base.twin is not None


@pytest.mark.parametrize("x_d", [[2.0, 0.0, 0.0], [1.5, 0.0, 0.0]])
def test_unreachable_or_singular_setpoints_raise_the_general_error(x_d):
    loop = _paper()
    general = dataclasses.replace(loop, fused_evaluation=False)
    z = loop.rest_state()
    z[6:9] = x_d
    with pytest.raises(ConfigurationError) as expected:
        general.rhs(0.0, z, np.zeros(3))
    with pytest.raises(ConfigurationError) as fused:
        loop.rhs(0.0, z, np.zeros(3))
    assert str(fused.value) == str(expected.value)


def _run(loop, case):
    force = np.atleast_1d(np.asarray(case.load.force, dtype=float))
    load = sim.LoadStep(force, case.load.step_time, case.load.duration)
    return sim.simulate(loop, load, case.axes)


@pytest.mark.parametrize("overrides", [[], ["admittance.variant=compensated"],
                                       ["load.contact_link=2", "load.contact_distance=0.25"]])
def test_whole_simulations_agree_with_the_general_loop(overrides):
    case = load_case("paper-L", overrides)
    loop = closed_loop(case)
    fused, general = _run(loop, case), _run(dataclasses.replace(loop, fused_evaluation=False),
                                            case)
    assert fused.success and general.success and fused.t.size == general.t.size == 3001
    # both are LSODA at rtol 1e-7, atol 1e-10 (positions to about 3e-9): they differ by
    # the integration error, not more
    np.testing.assert_allclose(fused.pose, general.pose, rtol=0, atol=2e-8)
    np.testing.assert_allclose(fused.states, general.states, rtol=0, atol=2e-6)
    np.testing.assert_allclose(fused.base_wrench, general.base_wrench, rtol=0, atol=2e-5)


def test_the_odeint_pass_agrees_with_solve_ivp(monkeypatch):
    case = load_case("paper-L")
    fast = _run(closed_loop(case), case)
    monkeypatch.setattr(sim, "_fast_window", lambda *args: None)
    reference = _run(closed_loop(case), case)
    np.testing.assert_allclose(fast.pose, reference.pose, rtol=0, atol=2e-8)
    np.testing.assert_allclose(fast.states, reference.states, rtol=0, atol=2e-6)
    assert fast.message == reference.message == "finished"


def test_a_diverging_run_is_decided_by_solve_ivp_as_before(monkeypatch):
    case = load_case("one-dof", ["impedance.inertia=0.5"])
    loop = closed_loop(case)
    calls = []
    original = sim._fast_window
    monkeypatch.setattr(sim, "_fast_window", lambda *a: calls.append(1) or original(*a))
    handed = _run(loop, case)
    assert calls and not handed.success
    monkeypatch.setattr(sim, "_fast_window", lambda *args: None)
    reference = _run(loop, case)
    assert handed.message == reference.message and "diverged at t = " in handed.message
    assert handed.diverged_at == reference.diverged_at and handed.n_rhs == reference.n_rhs
    np.testing.assert_array_equal(handed.states, reference.states)


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_the_controller_step_equals_the_general_route(variant):
    """AdmittanceController on the fused loop (its admittance and set-points) and on the
    general one: the same set-points, step by step, from the same filtered, delayed readings."""
    from fts_analysis.loops.controller import AdmittanceController

    case = load_case("paper-L", [f"admittance.variant={variant}", "implementation.delay=1",
                                 "implementation.sample_time=0.001",
                                 "implementation.filter_cutoff=100.0"])
    loop = closed_loop(case)
    general = dataclasses.replace(loop, fused_evaluation=False)
    fused_step = AdmittanceController(loop, case.implementation)
    general_step = AdmittanceController(general, case.implementation)
    rest = general.measured_wrench(loop.rest_state(), np.zeros(3))
    rng = np.random.default_rng(3)
    for wrench in rest + rng.normal(size=(300, 3)) * np.array([2.0, 2.0, 0.5]):
        _close(fused_step.step(wrench), general_step.step(wrench))
        for name in ("x_d", "dx_d", "dq_d"):
            _close(getattr(fused_step, name), getattr(general_step, name))
    assert np.abs(fused_step.x_d - loop.x0).max() > 1e-3  # the readings moved it
