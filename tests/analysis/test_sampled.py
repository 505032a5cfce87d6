"""The sampled-data admittance: discrete analysis, margins, the runtime controller, simulation."""

import numpy as np
import pytest
from fts_analyze.cli import app
from scipy.signal import cont2discrete
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.analysis.sampled import discrete_matrix, discrete_system, sampled_verdict
from fts_analysis.case.document import load_case
from fts_analysis.case.sections import Implementation
from fts_analysis.loops.one_dof import one_dof_loop
from fts_analysis.simulation.continuous import LoadStep
from fts_analysis.simulation.sampled import simulate_sampled
from fts_analysis.text.summaries import analysis_text
from tests.cli_runs import run_with_overrides

runner = CliRunner()


def one_dof(variant="basic", period=0.002, extra=()):
    return load_case("one-dof", [f"implementation.sample_time={period!r}",
                                 f"admittance.variant={variant}", *extra])


def by_hand(case, period):
    """The sampled 1-DOF loop composed from scipy's exact discretizations of its parts:
    plant (8) with PD (7) under held (x_d, x_d'), the admittance (13)/(18) under held F_b,
    and F_b = P (x - x_d) + D (x' - x_d') from (9)."""
    m, p, d = case.mass, case.controller.p, case.controller.d
    imp = case.impedance
    k = imp.stiffness if case.variant == "basic" else imp.stiffness * p / (p - imp.stiffness)
    plant = cont2discrete((np.array([[0, 1], [-p / m, -d / m]]),
                           np.array([[0, 0], [p / m, d / m]]), np.eye(2), np.zeros((2, 2))),
                          period, "zoh")
    admittance = cont2discrete((np.array([[0, 1], [-k / (imp.inertia - m),
                                                   -imp.damping / (imp.inertia - m)]]),
                                np.array([[0], [1 / (imp.inertia - m)]]), np.eye(2),
                                np.zeros((2, 1))), period, "zoh")
    (phi_p, gamma_p), (phi_a, gamma_a) = plant[:2], admittance[:2]
    c_z, c_s = np.array([[p, d]]), np.array([[-p, -d]])
    next_s = np.hstack([gamma_a @ c_z, phi_a + gamma_a @ c_s])
    next_z = np.hstack([phi_p, np.zeros((2, 2))]) + gamma_p @ next_s
    return np.vstack([next_z, next_s])


@pytest.mark.parametrize("variant", ["basic", "compensated"])
@pytest.mark.parametrize("period", [1e-4, 2e-3, 1e-2])
def test_one_dof_discrete_eigenvalues_are_the_exact_discretization(variant, period):
    case = one_dof(variant, period)
    ours = np.sort_complex(np.linalg.eigvals(discrete_matrix(one_dof_loop(case),
                                                             case.implementation)))
    expected = np.sort_complex(np.linalg.eigvals(by_hand(case, period)))
    np.testing.assert_allclose(ours, expected, atol=1e-12)


@pytest.mark.parametrize("preset", ["one-dof", "paper-L"])
def test_continuous_eigenvalues_come_back_as_the_period_goes_to_zero(preset):
    errors = []
    for period in (1e-4, 1e-5, 1e-6):
        case = load_case(preset, [f"implementation.sample_time={period!r}"])
        loop = api.closed_loop(case)
        continuous = np.linalg.eigvals(loop.linearize_at_rest()[0])
        s = np.log(np.linalg.eigvals(discrete_matrix(loop, case.implementation))) / period
        errors.append(max(np.min(np.abs(s - lam)) / abs(lam) for lam in continuous))
    # first order in T: each decade of T takes a decade off the error
    assert errors[2] < 2e-3 and errors[1] < 2e-2
    assert errors[2] < errors[1] / 5 < errors[0] / 25


@pytest.mark.parametrize("extra", [(), ("implementation.filter_cutoff=20.0",),
                                   ("implementation.filter_cutoff=20.0",
                                    "implementation.filter_order=2", "implementation.delay=3"),
                                   ("implementation.pd_sample_time=0.0005",
                                    "implementation.delay=1"),
                                   ("implementation.pd_sample_time=0.002",)])
def test_runtime_controller_on_the_plant_follows_the_discrete_linear_model(extra):
    """Second route: AdmittanceController and the RK4 plant against the matrix composition;
    the 1-DOF loop is linear, so they agree to the integrator's accuracy."""
    case = one_dof("basic", 0.002, extra)
    loop = one_dof_loop(case)
    run = simulate_sampled(loop, case.implementation, LoadStep(np.array([1.0]), 0.0, 1.0), ("x",))
    phi, gamma = discrete_system(loop, case.implementation)
    state, positions = np.zeros(phi.shape[0]), []
    for _ in run.t:
        positions.append(state[0])
        state = phi @ state + gamma @ np.array([1.0])
    np.testing.assert_allclose(run.pose[:, 0], positions, atol=1e-8)
    assert np.abs(run.pose[:, 0]).max() > 5e-3  # the response is not trivial


def test_a_fast_sampled_pd_comes_back_to_the_continuous_pd():
    continuous = load_case("paper-L", ["implementation.sample_time=0.001"])
    loop = api.closed_loop(continuous)
    reference = np.sort_complex(np.linalg.eigvals(discrete_matrix(loop, continuous.implementation)))
    gaps = []
    for pd_period in (1e-4, 1e-5):
        case = load_case("paper-L", ["implementation.sample_time=0.001",
                                     f"implementation.pd_sample_time={pd_period!r}"])
        z = np.linalg.eigvals(discrete_matrix(api.closed_loop(case), case.implementation))
        # the held torque adds n eigenvalues near 0; the others approach the continuous PD's
        z = z[np.abs(z) > 1e-3]
        gaps.append(max(np.min(np.abs(z - r)) for r in reference))
    assert gaps[1] < gaps[0] / 5 and gaps[1] < 2e-3  # first order in pd_sample_time


def test_the_delay_margin_is_the_first_loss_of_stability():
    """paper-L at 1 kHz: stable up to 17 samples, unstable from 18 to 23, stable again from 24
    to 54. The margin is 17: a design must survive every smaller delay."""
    from fts_analysis.analysis.sampled import spectral_radius

    loop = api.closed_loop(load_case("paper-L"))
    plain = sampled_verdict(loop, Implementation(1e-3))
    assert plain.stable and plain.largest_delay == 17
    radius = {d: spectral_radius(loop, Implementation(1e-3, delay=d)) for d in (17, 18, 23, 24)}
    assert radius[17] < 1 < radius[18] and radius[23] > 1 > radius[24]
    assert all(spectral_radius(loop, Implementation(1e-3, delay=d)) < 1 for d in range(18))


@pytest.fixture(scope="module")
def paper_l_bound():
    loop = api.closed_loop(load_case("paper-L"))
    return sampled_verdict(loop, Implementation(5e-4)).largest_period


def test_paper_l_simulated_inside_the_sample_time_bound_converges(paper_l_bound):
    period = 0.9 * paper_l_bound
    case = load_case("paper-L", [f"implementation.sample_time={period!r}", "load.duration=10.0"])
    run = api.simulate(case)
    assert run.success
    # a lightly damped mode rings (-0.31 1/s at 0.9 of the bound): it decays, towards the
    # basic law's offset F/K plus the PD's share, about 0.01 m
    early, late = (run.t > 2.0) & (run.t < 4.0), run.t > 8.0
    assert np.ptp(run.pose[late, 0]) < 0.3 * np.ptp(run.pose[early, 0])
    assert run.final_offset[0] == pytest.approx(0.01002, abs=1e-3)


def test_paper_l_simulated_outside_the_sample_time_bound_diverges(paper_l_bound):
    # +0.31 1/s at 1.1 of the bound: the ring grows until the set-point leaves the workspace
    period = 1.1 * paper_l_bound
    out = runner.invoke(app, ["simulate", "paper-L", "--set",
                              f"implementation.sample_time={period!r}", "--set",
                              "load.duration=40.0", "--json"])
    assert out.exit_code == 1 and "diverged at t =" in out.stderr


def test_paper_l_report_shows_the_largest_delay_and_sample_time(tmp_path):
    out_file = tmp_path / "sampled.html"
    out = runner.invoke(app, ["report", "paper-L", "--set", "implementation.sample_time=0.0005",
                              "--set", "implementation.delay=1", "--set", "load.duration=1.0",
                              "-o", str(out_file)])
    # stable, but it overshoots by 31% of K_d^-1 F (response_fidelity): exit 1, file written
    assert out.exit_code == 1 and "(FAIL)" in out.output, out.output
    text = out_file.read_text()
    assert "largest stable delay" in text and "largest stable sample time" in text
    assert "sampled at 0.0005 s: stable up to a delay of" in text  # in the verdict


def test_analysis_lists_the_margin_checks():
    case = load_case("paper-L", ["implementation.sample_time=0.001"])
    result = api.analyze(case)
    names = [c.name for c in result.checks]
    assert names[-5:] == ["sampled_stable", "delay_margin", "sample_time_margin",
                          "response_fidelity", "decay_rate"]
    assert "sample_time_margin" in analysis_text(result, case.load.force)
    assert result.to_json_dict()["sampled"]["largest_sample_time"] > 0.001


def test_paper_h_is_not_stable_sampled_at_1_khz():
    """A finding, kept visible: the paper's high gains need a faster admittance loop."""
    out = runner.invoke(app, ["check", "paper-H", "--set", "implementation.sample_time=0.001"])
    assert out.exit_code == 1 and "sampled_stable" in out.stdout


@pytest.mark.parametrize(("overrides", "message"), [
    (["implementation.delay=2"], "case key 'implementation.sample_time' is missing"),
    (["implementation.sample_time=0.001", "implementation.filter_order=3"],
     "case key 'implementation.filter_order' = 3: expected 1 or 2"),
    (["implementation.sample_time=-0.001"], "case key 'implementation.sample_time'"),
    (["implementation.sample_time=0.001", "implementation.delay=-1"], "implementation.delay"),
    (["implementation.sample_time=0.001", "implementation.filter_cutoff=0"],
     "implementation.filter_cutoff"),
    (["implementation.sample_time=0.001", "implementation.pd_sample_time=0.0003"],
     "case key 'implementation.pd_sample_time' = 0.0003: expected sample_time"),
    (["implementation.sample_time=0.001", "implementation.pd_sample_time=0.002"],
     "case key 'implementation.pd_sample_time' = 0.002"),
])
def test_bad_implementation_sections_exit_2(overrides, message):
    out = run_with_overrides("analyze", "paper-L", overrides)
    assert out.exit_code == 2 and message in out.stderr


def test_phi_functions_are_their_series_on_a_diagonal_matrix():
    """phi_k(a) = sum_j a^j / (j + k)!, on a diagonal a: (e^x - 1)/x, (e^x - 1 - x)/x^2 and
    (e^x - 1 - x - x^2/2)/x^3 entrywise (closed forms; 1e-12 relative)."""
    from fts_analysis.simulation.sampled import _phi_functions

    x = np.array([-3.0e3, -2.0, -0.5, 0.7])
    phi = _phi_functions(np.diag(x), 3)
    expected = [np.exp(x), np.expm1(x) / x, (np.expm1(x) - x) / x**2,
                (np.expm1(x) - x - x**2 / 2) / x**3]
    for got, want in zip(phi, expected):
        np.testing.assert_allclose(np.diag(got), want, rtol=1e-12)
        assert np.abs(got - np.diag(np.diag(got))).max() == 0.0


def test_exponential_steps_on_a_stiff_sensor_match_finer_runge_kutta(monkeypatch):
    """paper-L on a 1e7 N/m sensor at 1 kHz: the exponential steps (one step per period about
    a Jacobian refreshed every 5 periods, over 10x fewer evaluations than this reference)
    against classical Runge-Kutta at a quarter of its substep: poses within 1e-10 m (0.01 s;
    tests/simulation/test_sampled.py holds longer runs to the route they replaced)."""
    from fts_analysis.simulation import sampled as sampled_simulation

    case = load_case("paper-L", ["sensor.stiffness=[1e7, 1e7, 1e6]", "sensor.base_mass=0.5",
                                 "sensor.base_inertia=0.01", "implementation.sample_time=0.001",
                                 "load.duration=0.01"])
    fast = api.simulate(case)
    monkeypatch.setattr(sampled_simulation.SampledPlant, "_exponential_steps",
                        lambda self, jac: None)
    monkeypatch.setattr(sampled_simulation, "RK4_REACH", 0.05)
    reference = api.simulate(case)
    assert fast.success and reference.success
    assert reference.n_rhs > 10 * fast.n_rhs
    np.testing.assert_allclose(fast.pose, reference.pose, rtol=0, atol=1e-10)
    np.testing.assert_allclose(fast.base_wrench, reference.base_wrench, rtol=0, atol=1e-6)
