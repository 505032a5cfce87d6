"""The sampled simulation's exponential steps (simulation/sampled.py) against the integration
they replaced and against finer references, on short runs.

Routes compared (all from rest under paper-L's load at 1 kHz):
- rigid base: one ETDRK4 step per period about the rest Jacobian, against the classical
  Runge-Kutta substeps that ran before (RK4_REACH = 0.2, two per period) and against
  Runge-Kutta at a tenth of that substep (the reference);
- compliant sensor (1e7 N/m): ETDRK4 about a Jacobian refreshed at the current state every
  RELINEARIZE_PERIODS periods, against the exponential steps about the rest Jacobian that ran
  before (nine per period) and against those at a quarter of their step (the reference).
The tolerances are the old routes' own distance to the reference on the same run, with room.
"""

from __future__ import annotations

import numpy as np

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.loops.build import closed_loop
from fts_analysis.loops.controller import AdmittanceController
from fts_analysis.simulation import sampled

SENSOR = ["sensor.stiffness=[1e7, 1e7, 1e7]", "sensor.damping=[100, 100, 1]",
          "sensor.base_mass=0.5", "sensor.base_inertia=0.01"]


def _runge_kutta(monkeypatch, reach):
    monkeypatch.setattr(sampled.SampledPlant, "_exponential_steps", lambda self, jac: None)
    monkeypatch.setattr(sampled, "RK4_REACH", reach)


def _rest_exponential(monkeypatch, reach):
    """The exponential steps about the rest Jacobian (the route before RelinearizedSteps)."""
    def steps(self, jac):
        slow = float(np.abs(np.linalg.eigvals(sampled._rigid_jacobian(self.loop))).max())
        count = max(1, int(np.ceil(slow * self.period / reach)))
        return sampled.ExponentialSteps(jac, self.base.rest(), self.period / count, count)

    monkeypatch.setattr(sampled.SampledPlant, "_exponential_steps", steps)


def _distance(a, b):
    return float(np.abs(a.pose - b.pose).max())


def test_rigid_exponential_steps_against_runge_kutta(monkeypatch):
    """0.3 s of paper-L at 1 ms: half the evaluations; within 1e-9 m of Runge-Kutta at a tenth
    of the old substep (2.1e-10; the old two substeps: 9.5e-9 m), within 2e-8 m of the old run."""
    case = load_case("paper-L", ["implementation.sample_time=0.001", "load.duration=0.3"])
    new = api.simulate(case)
    with monkeypatch.context() as patch:
        _runge_kutta(patch, 0.2)
        old = api.simulate(case)
    with monkeypatch.context() as patch:
        _runge_kutta(patch, 0.02)
        reference = api.simulate(case)
    assert new.success and old.success and reference.success
    assert new.n_rhs == old.n_rhs // 2 == 4 * 300
    assert _distance(new, reference) < 1e-9 < _distance(old, reference)
    print("distances [m]: new", _distance(new, reference), "old", _distance(old, reference),
          "new-old", _distance(new, old))
    assert _distance(new, old) < 2e-8
    np.testing.assert_allclose(new.base_wrench, reference.base_wrench, rtol=0, atol=1e-6)


def test_the_step_on_the_acceleration_rows_is_the_full_step():
    """ExponentialSteps on a rigid base's q'' rows alone (q' is J's own row, so the remainder
    is zero there) against the same step over every row with f = (q', q''), from random
    states near rest under paper-L's load, one step and two substeps, and from a given first
    stage: to 1e-12 of the state's size."""
    loop = closed_loop(load_case("paper-L"))
    jac, n = sampled._rigid_jacobian(loop), loop.n
    rest = np.concatenate([loop.q0, np.zeros(n)])
    accelerations = loop.held_accelerations(loop.q0 + 0.01, np.full(n, 0.1), np.array(
        [5.0, -3.0, 0.5]))
    rng = np.random.default_rng(3)
    for substeps in (1, 2):
        rows = sampled.ExponentialSteps(jac, rest, 1e-3 / substeps, substeps, slice(n, 2 * n))
        full = sampled.ExponentialSteps(jac, rest, 1e-3 / substeps, substeps)
        for _ in range(5):
            y = rest + rng.normal(size=2 * n) * 0.05
            want = full.advance(lambda v: np.concatenate([v[n:], accelerations(v)]), y)
            for got in (rows.advance(accelerations, y),
                        rows.advance(accelerations, y, accelerations(y))):
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(y).max())
        assert rows.evaluations == 5 * (4 * substeps + 4 * substeps - 1)


def test_compliant_relinearized_steps_against_the_rest_exponential(monkeypatch):
    """0.15 s of paper-L on a 1e7 N/m sensor at 1 ms: under a quarter of the old evaluations;
    within 2e-9 m of the reference (8.6e-10; the old route 5.0e-10) and of the old run
    (6.2e-10); F_b within 5e-5 N of the reference. J refreshed every period is
    closer still (the limit of the refreshes)."""
    case = load_case("paper-L", [*SENSOR, "implementation.sample_time=0.001",
                                 "load.duration=0.15"])
    new = api.simulate(case)
    with monkeypatch.context() as patch:
        _rest_exponential(patch, 0.035)
        old = api.simulate(case)
    with monkeypatch.context() as patch:
        _rest_exponential(patch, 0.035 / 4)
        reference = api.simulate(case)
    assert new.success and old.success and reference.success
    assert 4 * new.n_rhs < old.n_rhs
    assert _distance(new, reference) < 2e-9
    assert _distance(new, old) < 2e-9
    np.testing.assert_allclose(new.base_wrench, reference.base_wrench, rtol=0, atol=5e-5)
    with monkeypatch.context() as patch:
        patch.setattr(sampled, "RELINEARIZE_PERIODS", 1)
        every = api.simulate(case)
    print("distances [m]: new", _distance(new, reference), "old", _distance(old, reference),
          "new-old", _distance(new, old), "every period", _distance(every, reference))
    assert _distance(every, reference) < _distance(new, reference)


def test_a_linear_plant_is_stepped_exactly():
    """The 1-DOF loop sampled: its plant is linear, so one exponential step per period is the
    exact discretization; against the zero-order-hold recursion x+ = e^{AT} x + (int e^{As}
    ds) B u of the same plant and the controller's own steps, to 1e-12 relative."""
    case = load_case("one-dof", ["implementation.sample_time=0.001", "load.duration=0.2"])
    new = api.simulate(case)
    assert new.success
    loop = closed_loop(case)
    jac = sampled._rigid_jacobian(loop)
    phi = sampled._phi_functions(jac * 1e-3, 1)
    controller = AdmittanceController(loop, case.implementation)
    force = np.atleast_1d(np.asarray(case.load.force, dtype=float))
    y, rest, poses = np.concatenate([loop.q0, [0.0]]), np.concatenate([loop.q0, [0.0]]), []
    for k in range(new.t.size):
        t = k * 1e-3
        f = force if t >= case.load.step_time else np.zeros_like(force)
        q_d, dq_d = controller.q_d, controller.dq_d
        poses.append(loop.model.kinematics(y[:1]).x.copy())
        controller.step(loop.plant(y[:1], y[1:], q_d, dq_d, f)[1], y[:1])
        rate = np.concatenate([[0.0], loop.plant(rest[:1], rest[1:], controller.q_d,
                                                 controller.dq_d, f)[0]])
        y = rest + phi[0] @ (y - rest) + 1e-3 * phi[1] @ rate
    np.testing.assert_allclose(new.pose, np.array(poses), rtol=1e-12, atol=1e-15)
