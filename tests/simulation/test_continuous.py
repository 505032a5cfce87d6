"""Nonlinear simulation: the paper's Figs. 6-8, linear agreement, passivity, divergence,
contacts."""

import csv
import json

import numpy as np
import pytest
from fts_analyze.cli import app
from scipy.linalg import expm
from typer.testing import CliRunner

from fts_analysis.api import analyze, closed_loop, simulate
from fts_analysis.case.document import load_case
from fts_analysis.plotting.response import response_figure

runner = CliRunner()
COMPENSATED = ["admittance.variant=compensated"]


@pytest.fixture(scope="module")
def runs():
    """The three runs of Figs. 6-8: (24) with L, (28) with L, (28) with H."""
    return {
        "fig6": simulate(load_case("paper-L")),
        "fig7": simulate(load_case("paper-L", COMPENSATED)),
        "fig8": simulate(load_case("paper-H", COMPENSATED)),
    }


def test_fig6_basic_with_l_leaves_a_steady_state_error(runs):
    run = runs["fig6"]
    assert run.success
    # desired static offset F/K_x = 0.01 m; (24) with L ends 2.4e-3 relative beyond it
    assert run.final_offset[0] / 0.01 - 1 > 1.5e-3
    assert run.desired_final_offset[0] == pytest.approx(0.01, rel=2e-4)  # (19) nearly settled


def test_fig7_compensated_with_l_removes_it(runs):
    equilibrium = analyze(load_case("paper-L", COMPENSATED)).equilibrium["x"][0]
    assert abs(equilibrium - 0.01) < 1e-7
    long_run = simulate(load_case("paper-L", [*COMPENSATED, "load.duration=8"]))
    assert abs(long_run.final_offset[0] - equilibrium) < 1e-7
    assert (abs(runs["fig7"].final_offset[0] / 0.01 - 1)
            < abs(runs["fig6"].final_offset[0] / 0.01 - 1))


def test_fig8_higher_gains_shrink_the_transient_in_y_and_phi(runs):
    low, high = runs["fig7"].max_offset, runs["fig8"].max_offset
    assert high[1] < low[1] and high[2] < low[2]
    assert high[1] < 0.5 * low[1] and high[2] < 0.5 * low[2]


def test_linear_and_nonlinear_responses_agree_for_a_small_force():
    case = load_case("paper-L", ["load.force=[0.01, 0.0, 0.0]", "load.duration=1.5"])
    run = simulate(case)
    loop = closed_loop(case)
    a, b = loop.linearize_at_rest()
    jac = loop.model.kinematics(loop.q0).jacobian
    force = np.array([0.01, 0.0, 0.0])
    for t, pose in zip(run.t[::100], run.pose[::100]):
        dz = np.linalg.solve(a, (expm(a * t) - np.eye(12)) @ b @ force)
        np.testing.assert_allclose(pose - loop.x0, jac @ dz[:3], atol=0.01 * 1e-4)


def test_default_tolerances_are_accurate_to_1e_8_in_position():
    # the 1-DOF loop is linear, so its exact step response is a matrix exponential
    case = load_case("one-dof")
    run = simulate(case)
    loop = closed_loop(case)
    a, b = loop.linearize_at_rest()
    exact = np.array([np.linalg.solve(a, (expm(a * t) - np.eye(4)) @ b[:, 0])[0] for t in run.t])
    assert np.abs(run.pose[:, 0] - loop.x0[0] - exact).max() < 1e-8


def storage(case, states):
    """Section III storage function at each state (x, x', x_d, x_d'), the general loop's order."""
    m, m_d, k = case.mass, case.impedance.inertia, case.impedance.stiffness
    p = case.controller.p
    x, dx, x_d, dx_d = states.T
    return 0.5 * m * dx**2 + 0.5 * (m_d - m) * dx_d**2 + 0.5 * p * (x - x_d) ** 2 + 0.5 * k * x_d**2


@pytest.mark.parametrize("variant", ["basic"])
def test_simulated_1dof_run_is_passive(variant):
    case = load_case("one-dof", [f"admittance.variant={variant}", "load.force=2.5"])
    run = simulate(case)
    s = storage(case, run.states)
    supplied = 2.5 * (run.states[-1, 0] - run.states[0, 0])  # int x' F dt for a constant F
    assert s[-1] - s[0] <= supplied
    # and the gap is the dissipation int D_d x_d'^2 + D (x' - x_d')^2 dt (trapezoid, 1 ms)
    dx, dx_d = run.states[:, 1], run.states[:, 3]
    rate = case.impedance.damping * dx_d**2 + case.controller.d * (dx - dx_d) ** 2
    dissipated = np.trapezoid(rate, run.t)
    assert supplied - (s[-1] - s[0]) == pytest.approx(dissipated, rel=1e-3)


def test_unstable_1dof_design_diverges_with_exit_1():
    result = runner.invoke(app, ["simulate", "one-dof", "--set", "impedance.inertia=0.5"])
    assert result.exit_code == 1
    assert "diverged at t = " in result.stderr
    data = json.loads(runner.invoke(app, ["simulate", "one-dof", "--set",
                                          "impedance.inertia=0.5", "--json"]).stdout)
    assert data["success"] is False and 0 < data["diverged_at"] < 1.0


def test_force_on_link_2_moves_the_arm_compliantly(tmp_path):
    case = load_case("paper-L", ["load.contact_link=2", "load.contact_distance=0.25"])
    run = simulate(case)
    assert run.success
    moved = np.linalg.norm(run.final_offset[:2])
    assert 1e-4 < moved < 0.05  # felt and followed, bounded
    # the base sensor feels the contact: the change of F_b at rest is the applied force and
    # its moment r x f about the sensor origin; a wrist sensor distal to link 2 reads nothing
    arm, zero = closed_loop(case).model, np.zeros(3)
    q = run.states[-1, :3]
    f_b_rest = arm.base_wrench(q, zero, zero)
    tau_b, _ = arm.external_torques(q, np.array([1.0, 0.0, 0.0]), case.load.contact)
    # at 3 s the arm still moves a little (slowest pole -0.99 1/s): inertial residue < 5e-3
    np.testing.assert_allclose(run.base_wrench[-1] - f_b_rest, tau_b, atol=5e-3)
    assert tau_b[0] == 1.0 and tau_b[2] != 0.0
    figure = tmp_path / "contact.svg"
    result = runner.invoke(app, ["simulate", "paper-L", "--set", "load.contact_link=2", "--set",
                                 "load.contact_distance=0.25", "--plot", str(figure)])
    assert result.exit_code == 0 and figure.read_text().count("<path") > 10


def test_csv_and_json_contracts(tmp_path):
    out = tmp_path / "run.csv"
    result = runner.invoke(app, ["simulate", "paper-L", "--csv", str(out), "--json",
                                 "--set", "load.duration=0.2"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    for key in ("final_offset", "max_offset", "desired_final_offset", "success", "message",
                "n_rhs", "compute_seconds"):
        assert key in data
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["t", "q1", "q2", "q3", "x", "y", "phi", "x_d", "y_d", "phi_d", "fb_x",
                       "fb_y", "fb_mz"]
    first = [float(v) for v in rows[1]]
    # absolute values: the tip starts at x_0 = (0.5 + sqrt(0.5), 0, 0) for q0 of the preset
    assert first[0] == 0.0 and first[4] == pytest.approx(0.5 + np.sqrt(0.5), rel=1e-15)
    assert first[11] == pytest.approx(-3 * 9.81, abs=0.5)  # the weight on the sensor, plus F
    assert len(rows) == 1 + 201
    # the pre-step equilibrium, closed form: the 3 kg carried, its moment g * sum m_i x_i
    # of the link centres at q0 (absolute angles pi/4, -pi/4, 0)
    centres = np.cumsum([0.0, 0.5 * np.sqrt(0.5), 0.5 * np.sqrt(0.5)]) + 0.25 * np.array(
        [np.sqrt(0.5), np.sqrt(0.5), 1.0])
    f_x, f_y, m_z = data["rest_base_wrench"]
    assert abs(f_x) < 1e-6 and f_y == pytest.approx(-3 * 9.81, abs=1e-4)
    assert abs(m_z) == pytest.approx(9.81 * centres.sum(), abs=1e-4)
    assert abs(m_z) == pytest.approx(16.326, abs=1e-3)
    one = tmp_path / "one.csv"
    assert runner.invoke(app, ["simulate", "one-dof", "--csv", str(one)]).exit_code == 0
    assert next(csv.reader(one.open())) == ["t", "x", "x_d", "fb"]


@pytest.mark.parametrize(("args", "message"), [
    (["--rtol", "0"], "--rtol = 0: expected a number between 0 and 1"),
    (["--plot", "x.pdf"], "--plot 'x.pdf': expected a file ending in .svg or .png"),
])
def test_bad_simulation_options_exit_2(args, message, tmp_path):
    result = runner.invoke(app, ["simulate", "one-dof", *args])
    assert result.exit_code == 2 and message in result.stderr


@pytest.mark.parametrize("step_time", [0.0005, 0.2505])
def test_a_load_step_between_samples_starts_the_loaded_window_at_the_step(step_time):
    """The unloaded window ends at the step itself (0.0005 s raised IndexError before: no
    sample inside it); the 1 ms samples equal those of a 0.5 ms grid on which the step lies."""
    from fts_analysis.simulation import continuous as sim

    case = load_case("paper-L", [f"load.step_time={step_time}", "load.duration=0.6"])
    loop = closed_loop(case)
    load = sim.LoadStep(np.asarray(case.load.force, dtype=float), step_time, 0.6)
    coarse = sim.simulate(loop, load, case.axes)
    fine = sim.simulate(loop, load, case.axes, sample_time=5e-4)
    assert coarse.success and coarse.t.size == 601 and fine.t.size == 1201
    np.testing.assert_allclose(fine.t[::2], coarse.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fine.pose[::2], coarse.pose, rtol=0, atol=2e-8)
    loaded = coarse.t >= step_time
    assert np.all(coarse.base_wrench[loaded][:1] != coarse.base_wrench[0])


def test_the_plot_reads_f_b_from_the_pre_step_equilibrium():
    """simulate --plot: the step is at t = 0, so the first sample is already loaded; the plot's
    rest is the equilibrium before it (f_x = 0, f_y = -29.43 N), drawn, and every curve is the
    change from it."""
    run = simulate(load_case("paper-L", ["load.duration=0.3"]))
    figure = response_figure(run)
    force = next(ax for ax in figure.axes if ax.get_title().startswith("base sensor force"))
    labels = [line.get_label() for line in force.get_lines()]
    assert labels == ["rest: pre-step equilibrium", "f_x (rest 0 N)", "f_y (rest -29.43 N)"]
    f_x = force.get_lines()[1].get_ydata()
    np.testing.assert_allclose(f_x + run.rest_base_wrench[0], run.base_wrench[:, 0], atol=1e-9)
