"""[requirements]: each requirement against an independent route, passing and failing."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.analysis.requirements import margin_requirement
from fts_analysis.case.document import load_case

runner = CliRunner()


def check_of(result, name):
    return next(c for c in result.checks if c.name == name)


def simulated_error(case) -> float:
    """max_t |x - x_des| / |K_d^-1 F| on the loaded x axis, from the simulation."""
    run = api.simulate(case)
    static = np.linalg.solve(np.atleast_2d(case.impedance.stiffness),
                             np.atleast_1d(case.load.force))[0]
    return float(np.abs(run.pose[:, 0] - run.desired_pose[:, 0]).max() / abs(static))


def test_one_dof_fidelity_equals_the_simulated_error_curve():
    """The 1-DOF loop is linear: its simulation (tested against the matrix exponential) is
    the linear step response; both sample the same error curve (peak at t = 0.55 s)."""
    case = load_case("one-dof", ["load.duration=4.0"])
    check = check_of(api.analyze(case), "response_fidelity")
    assert check.passed
    assert check.values["error"] == pytest.approx(simulated_error(case), rel=2e-4)
    assert check.values["error"] == pytest.approx(0.0216, abs=5e-4)


def test_paper_l_fidelity_is_the_small_load_limit_of_the_nonlinear_response():
    case = load_case("paper-L", ["load.force=[0.001, 0.0, 0.0]", "load.duration=2.0"])
    check = check_of(api.analyze(case), "response_fidelity")
    assert check.values["axis"] == "x"
    assert check.values["error"] == pytest.approx(simulated_error(case), rel=2e-2)


def test_sampled_paper_l_fails_fidelity_like_the_controller_on_the_plant():
    """Second route: AdmittanceController on the continuous plant (RK4 between samples), the
    nonlinear sampled loop, under a load small enough to be linear (their curves agree to
    9e-4 of K_d^-1 F). Under the case's 1 N the nonlinear loop overshoots more, 0.94 (0.0191 m
    against the desired 0.0105 m peak): it sits at |z| = 0.9998, where a small shift of the
    pole matters."""
    case = load_case("paper-L", ["implementation.sample_time=0.001", "load.duration=1.5",
                                 "load.force=[0.01, 0.0, 0.0]"])
    check = check_of(api.analyze(case), "response_fidelity")
    assert not check.passed and check.values["limit"] == 0.25
    assert check.values["error"] == pytest.approx(simulated_error(case), abs=2e-3)
    assert check.values["error"] == pytest.approx(0.898, abs=2e-3)


def one_dof_roots(m, m_d, d_d, k, p, d):
    """Characteristic polynomial of (14)-(15), multiplied out by hand."""
    left = np.polymul([m, d, p], [m_d - m, d_d + d, k + p])
    return np.roots(np.polysub(left, np.polymul([d, p], [d, p])))


@pytest.mark.parametrize("params", [(1.0, 5.0, 31.3, 100.0, 5000.0, 98.99),
                                    (2.0, 2.5, 3.0, 40.0, 300.0, 20.0)])
def test_decay_ratio_against_the_one_dof_characteristic_polynomial(params):
    m, m_d, d_d, k, p, d = params
    case = load_case("one-dof", [f"robot.mass={m}", f"impedance.inertia={m_d}",
                                 f"impedance.damping={d_d}", f"impedance.stiffness={k}",
                                 f"position_controller.p={p}", f"position_controller.d={d}"])
    values = check_of(api.analyze(case), "decay_rate").values
    closed = -one_dof_roots(*params).real.max()
    desired = -np.roots([m_d, d_d, k]).real.max()
    assert values["closed_loop_rate"] == pytest.approx(closed, rel=1e-7)
    assert values["desired_rate"] == pytest.approx(desired, rel=1e-12)
    assert values["ratio"] == pytest.approx(closed / desired, rel=1e-7)


def test_sampled_decay_is_ln_z_over_t_and_tends_to_the_continuous_one():
    from fts_analysis.analysis.sampled import spectral_radius

    rates = {}
    for period in (0.001, 0.0001):
        case = load_case("paper-L", [f"implementation.sample_time={period}"])
        values = check_of(api.analyze(case), "decay_rate").values
        radius = spectral_radius(api.closed_loop(case), case.implementation)
        assert values["closed_loop_rate"] == pytest.approx(-np.log(radius) / period, rel=1e-9)
        rates[period] = values["closed_loop_rate"]
    continuous = check_of(api.analyze(load_case("paper-L")), "decay_rate").values
    assert rates[0.001] == pytest.approx(0.1994, abs=1e-3)  # the 0.2 1/s
    # the rate error shrinks like T: 0.79 1/s at 1 ms, 0.06 1/s at 0.1 ms
    assert abs(rates[0.0001] - continuous["closed_loop_rate"]) < 0.1


@pytest.mark.parametrize("preset", ["one-dof", "paper-L", "paper-H", "arm6"])
def test_continuous_presets_pass_with_the_default_requirements(preset):
    out = runner.invoke(app, ["check", preset, "--json"])
    assert out.exit_code == 0, out.output
    payload = json.loads(out.stdout)
    names = {c["name"]: c["passed"] for c in payload["checks"]}
    assert names["response_fidelity"] and names["decay_rate"]
    assert payload["requirements"]["max_response_error"] == 0.25
    assert payload["requirements"]["min_decay_ratio"] == 0.5


def test_paper_l_at_1_khz_fails_on_decay_and_fidelity():
    out = runner.invoke(app, ["check", "paper-L", "--set", "implementation.sample_time=0.001",
                              "--json"])
    assert out.exit_code == 1
    failed = [c["name"] for c in json.loads(out.stdout)["checks"] if not c["passed"]]
    assert failed == ["response_fidelity", "decay_rate"]


@pytest.mark.parametrize(("override", "name", "passes"), [
    ("requirements.max_response_error=0.002", "response_fidelity", False),  # error 0.0028
    ("requirements.max_response_error=0.004", "response_fidelity", True),
    ("requirements.min_decay_ratio=1.01", "decay_rate", False),  # ratio 1.00003
    ("requirements.min_decay_ratio=0.99", "decay_rate", True),
])
def test_default_requirements_pass_and_fail_at_their_limits(override, name, passes):
    assert check_of(api.analyze(load_case("paper-L", [override])), name).passed is passes


@pytest.mark.parametrize(("limit", "passes"), [(0.1, True), (0.01, False)])
def test_stiffness_error_against_the_effective_stiffness(limit, passes):
    result = api.analyze(load_case("paper-L", [f"requirements.max_stiffness_error={limit}"]))
    check = check_of(result, "stiffness_error")
    effective = np.diag(np.array(result.effective_stiffness))
    expected = np.abs(effective - [100.0, 100.0, 10.0]) / [100.0, 100.0, 10.0]
    assert check.values["error"] == pytest.approx(expected.max(), rel=1e-12)
    assert check.passed is passes


@pytest.mark.parametrize(("limit", "passes"), [(0.1, True), (0.01, False)])
def test_drift_of_an_unmodelled_payload_is_its_weight_over_k_d(limit, passes):
    """(24) drifts by K_d^-1 m g: 0.5 kg on K_y = 100 N/m moves y by 4.9 cm."""
    result = api.analyze(load_case("paper-L", ["plant.payload=0.5",
                                               f"requirements.max_drift={limit}"]))
    check = check_of(result, "drift")
    # first order: the weight on the series stiffness (K_d^-1 + J P^-1 J^T)^-1 (0.0524 m)
    series = np.array(result.extra["series_stiffness"])
    expected = np.linalg.solve(series, [0.0, -0.5 * 9.81, 0.0])[1]
    assert check.values["drift"] == pytest.approx(abs(expected), rel=2e-3)
    assert check.passed is passes


@pytest.mark.parametrize(("override", "name", "passes"), [
    ("requirements.min_sample_time_margin=0.05", "sample_time_margin_requirement", True),
    ("requirements.min_sample_time_margin=0.1", "sample_time_margin_requirement", False),
    ("requirements.min_delay_margin=10", "delay_margin_requirement", True),
    ("requirements.min_delay_margin=20", "delay_margin_requirement", False),
])
def test_margin_requirements_against_the_margins(override, name, passes):
    """paper-L at 1 kHz: stable up to 1.0678 ms (a relative margin of 0.068) and 17 samples."""
    result = api.analyze(load_case("paper-L", ["implementation.sample_time=0.001", override]))
    sampled = result.extra["sampled"]
    check = check_of(result, name)
    expected = (sampled["largest_sample_time"] / 0.001 - 1.0 if "sample" in name
                else sampled["largest_delay"])
    assert check.values["margin"] == pytest.approx(expected, rel=1e-12)
    assert check.passed is passes


@pytest.mark.parametrize(("override", "message"), [
    ("requirements.min_delay_margin=2", "needs an [implementation] section"),
    ("requirements.max_response_error=-1", "requirements.max_response_error"),
    ("requirements.min_decay_ratio=0", "requirements.min_decay_ratio"),
    ("requirements.bogus=1", "requirements.bogus"),
])
def test_bad_requirements_exit_2(override, message):
    out = runner.invoke(app, ["check", "paper-L", "--set", override])
    assert out.exit_code == 2 and message in out.stderr


def test_without_load_each_axis_gets_a_unit_step():
    case = load_case("paper-L", ["load.force=[0.0, 0.0, 0.0]"])
    check = check_of(api.analyze(case), "response_fidelity")
    assert check.passed and "unit load" in check.detail


def test_a_margin_beyond_its_search_cap_is_at_least_the_cap_and_never_certifies_more():
    """A search that found no bound certifies the cap only: a delay margin of at least
    200 - 3 samples passes a requirement of 150 and fails one of 1e6; a sample-time margin of
    at least 1 s / 1 ms - 1 = 999 passes 10 and fails 1e6 (the cap's closed form)."""
    sampled = {"largest_delay": None, "delay": 3, "largest_sample_time": None,
               "sample_time": 1e-3, "max_abs_eigenvalue": 0.5}
    passed = margin_requirement("min_delay_margin", sampled, 150, False)
    assert passed.passed and passed.values["at_least"] and passed.values["cap"] == 197
    failed = margin_requirement("min_delay_margin", sampled, 1_000_000, False)
    assert not failed.passed and "beyond what was searched" in failed.detail
    assert "200 samples" in failed.detail
    relative = margin_requirement("min_sample_time_margin", sampled, 1e6, True)
    assert not relative.passed and relative.values["cap"] == pytest.approx(999.0, rel=1e-12)
    assert margin_requirement("min_sample_time_margin", sampled, 10, True).passed
