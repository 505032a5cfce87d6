"""The Cartesian loop (24)/(28) on the paper's arm: linearization, equilibrium, stiffness,
checks."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from typer.testing import CliRunner

from fts_analysis.api import analyze
from fts_analysis.case.document import load_case
from fts_analysis.loops.build import planar_loop

runner = CliRunner()
COMPENSATED = ["admittance.variant=compensated"]
VARIANTS = [[], COMPENSATED, [*COMPENSATED, "admittance.solver=exact"]]


def eigenvalues_of(output: str) -> np.ndarray:
    return np.array([complex(re, im) for re, im in json.loads(output)["eigenvalues"]])


@pytest.mark.parametrize("preset", ["paper-L", "paper-H"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_analyze_gives_12_eigenvalues_near_the_desired_poles(preset, variant):
    sets = [x for v in variant for x in ("--set", v)]
    result = runner.invoke(app, ["analyze", preset, "--json", *sets])
    assert result.exit_code == 0, result.output
    eig = eigenvalues_of(result.stdout)
    assert eig.size == 12
    # desired poles of (19): roots of 5 s^2 + 31.3 s + 100 (x, y) and 5 s^2 + 9.9 s + 10 (phi).
    # (28) raises the admittance's own stiffness to K_d P/(P - K_d) along each joint direction,
    # which moves its slow poles: with gains L the y pole sits at -3.13 +- 3.43j (7 % away).
    tolerance = 0.02 if not variant else 0.1
    for poly, count in (([5, 31.3, 100], 2), ([5, 9.9, 10], 1)):
        for pole in np.roots(poly):
            near = np.abs(eig - pole) < tolerance * abs(pole)
            assert near.sum() >= count, (pole, eig)
    data = json.loads(result.stdout)
    assert set(data["equilibrium"]) == {"q", "x", "x_d"}
    assert len(data["effective_stiffness"]) == 3


@pytest.mark.parametrize("variant", VARIANTS)
def test_closed_form_linearization_matches_finite_differences(variant):
    loop = planar_loop(load_case("paper-L", variant))
    a, b = loop.linearize_at_rest()
    a_fd, b_fd = loop.linearize(loop.rest_state(), np.zeros(3), step=1e-5)
    np.testing.assert_allclose(a, a_fd, rtol=0, atol=1e-8 * np.abs(a).max())
    np.testing.assert_allclose(b, b_fd, rtol=0, atol=1e-8 * np.abs(b).max())


def test_contact_linearization_matches_finite_differences():
    loop = planar_loop(load_case("paper-L", ["load.contact_link=2", "load.contact_distance=0.25"]))
    a, b = loop.linearize_at_rest()
    _, b_fd = loop.linearize(loop.rest_state(), np.zeros(3), step=1e-5)
    np.testing.assert_allclose(b, b_fd, rtol=0, atol=1e-8 * np.abs(b).max())


def test_linear_response_matches_the_nonlinear_one_for_a_small_force():
    loop = planar_loop(load_case("paper-L"))
    a, b = loop.linearize_at_rest()
    force = np.array([0.01, 0.0, 0.0])
    z0 = loop.rest_state()
    times = np.linspace(0.0, 1.5, 16)
    nonlinear = solve_ivp(loop.rhs, (0, times[-1]), z0, t_eval=times, args=(force,),
                          method="LSODA", rtol=1e-10, atol=1e-12)
    assert nonlinear.success
    # exact linear step response: z(t) = z0 + A^-1 (e^{At} - I) B F
    linear = np.array([z0 + np.linalg.solve(a, (expm(a * t) - np.eye(12)) @ b @ force)
                       for t in times])
    x_nl = np.array([loop.pose(z) for z in nonlinear.y.T]) - loop.x0
    x_lin = np.array([loop.pose(z) for z in linear]) - loop.x0
    peak = np.abs(x_lin[:, 0]).max()  # about 1e-4 m
    # nonlinear effects scale with the force squared: below 1 % of the peak at 0.01 N
    np.testing.assert_allclose(x_nl, x_lin, rtol=0, atol=0.01 * peak)


@pytest.mark.parametrize("variant", VARIANTS)
def test_equilibrium_satisfies_the_static_equations(variant):
    case = load_case("paper-L", variant)
    loop = planar_loop(case)
    z = loop.equilibrium(case.load.force)
    q, dq, x_d, dx_d = loop.split(z)
    arm, f = loop.model, case.load.force
    q_d = arm.inverse_kinematics(x_d)
    kin, kin_d = arm.kinematics(q), arm.kinematics(q_d)
    zero = np.zeros(3)
    # joint statics of (4) with (25): P (q_d - q) + J^T F = 0   [N m]
    np.testing.assert_allclose(loop.p @ (q_d - q) + kin.jacobian.T @ f, 0, atol=1e-10)
    # admittance statics: stiffness term = J_b^-T(q_d) (F_b + g_b(q_d)), F_b from (5) at rest
    f_b = kin.base_jacobian.T @ f - arm.dynamics(q, zero).base_gravity
    rhs = np.linalg.solve(kin_d.base_jacobian.T, f_b + arm.dynamics(q_d, zero).base_gravity)
    np.testing.assert_allclose(loop.stiffness_term(x_d, q_d, kin_d.jacobian), rhs, atol=1e-10)


@pytest.mark.parametrize("preset", ["paper-L", "paper-H"])
@pytest.mark.parametrize("solver", ["first-order", "exact"])
def test_compensated_x_offset_is_f_over_k(preset, solver):
    result = analyze(load_case(preset, [*COMPENSATED, f"admittance.solver={solver}"]))
    # F / K_x = 1 N / 100 N/m; the remainder (2.3e-6 relative with L) comes from J_b, g_b at q_d
    assert result.equilibrium["x"][0] == pytest.approx(0.01, rel=1e-5)


def test_basic_l_leaves_the_series_stiffness_error():
    result = analyze(load_case("paper-L"))
    relative = result.equilibrium["x"][0] / 0.01 - 1
    assert 2.0e-3 < relative < 2.8e-3  # about 2.4e-3: the PD's compliance J P^-1 J^T in series


@pytest.mark.parametrize(("preset", "bound"), [("paper-L", 0.1), ("paper-H", 0.01)])
def test_basic_effective_stiffness_is_the_series_stiffness_to_first_order(preset, bound):
    result = analyze(load_case(preset))
    effective = np.array(result.effective_stiffness)
    series = np.array(result.extra["series_stiffness"])
    # they differ by O(1/P) (g_b evaluated at q_d), so tenfold gains shrink the gap tenfold
    assert np.abs(effective - series).max() < bound
    assert np.abs(effective - series).max() > bound / 100


def test_effective_stiffness_is_the_inverse_sensitivity_of_the_equilibrium():
    case = load_case("paper-L")
    loop = planar_loop(case)
    result = analyze(case)
    # a second route: central differences of the equilibrium itself in the load
    h = 1e-3
    columns = []
    for e in np.eye(3):
        up = loop.pose(loop.equilibrium(case.load.force + h * e))
        down = loop.pose(loop.equilibrium(case.load.force - h * e))
        columns.append((up - down) / (2 * h))
    np.testing.assert_allclose(np.array(result.effective_stiffness),
                               np.linalg.inv(np.column_stack(columns)), rtol=1e-5, atol=1e-5)


def test_heavy_links_fail_the_inertia_condition():
    result = runner.invoke(app, ["check", "paper-L", "--set", "robot.link_masses=[3.0, 3.0, 3.0]"])
    assert result.exit_code == 1
    assert "[FAIL] inertia_condition" in result.stdout


def test_check_passes_on_the_paper_presets():
    for preset in ("paper-L", "paper-H"):
        assert runner.invoke(app, ["check", preset]).exit_code == 0


def test_too_stiff_for_p_fails_the_stiffness_bound():
    result = runner.invoke(app, ["check", "paper-L", "--set", "admittance.variant=compensated",
                                 "--set", "impedance.stiffness=[100.0, 100.0, 2000.0]"])
    assert result.exit_code == 1 and "[FAIL] stiffness_bound" in result.stdout


@pytest.mark.parametrize(("override", "message"), [
    ("robot.q0=[0.5, 0.0, 0.3]", "the Jacobian J is singular"),
    ("robot.elbow=down", "does not match q0"),
    ("impedance.stiffness=[[100.0, 1.0], [1.0, 100.0]]", "is 2x2; expected 3x3"),
    ("impedance.stiffness=[[100.0, 1.0, 0.0], [0.0, 100.0, 0.0], [0.0, 0.0, 10.0]]",
     "not symmetric"),
    ("impedance.inertia=[[5.0, 0.0], [0.0, 5.0, 1.0]]", "expected a square"),
    ("position_controller.p=[5000.0, -1.0, 1000.0]", "must be positive definite"),
    ("robot.link_lengths=[0.5, 0.5]", "needs at least 3 joints"),
    ("robot.link_lengths=[0.5, 0.5, 0.5, 0.5]", "has 3 entries; expected 4 (one per link)"),
    ("robot.q0=[0.1, -0.2]", "'robot.q0' has 2 entries; expected 3"),
    ("load.contact_distance=0.2", "needs 'load.contact_link'"),
    ("load.force=[1.0, 0.0]", "'load.force' has 2 entries; expected 3"),
    ("admittance.solver=magic", "'admittance.solver' = 'magic': expected one of"),
])
def test_bad_planar_configurations_exit_2(override, message):
    result = runner.invoke(app, ["analyze", "paper-L", "--set", override])
    assert result.exit_code == 2, result.output
    assert message in result.stderr and "Traceback" not in result.stderr


def test_a_contact_link_alone_is_its_far_end():
    """load.contact_link without a distance loads the link's far end: link 2 of paper-L is
    0.5 m long, so the same point as contact_distance = 0.5 (issue 28: a sweep over the
    distance alone on a case that sets the link)."""
    alone = analyze(load_case("paper-L", ["load.contact_link=2"]))
    given = analyze(load_case("paper-L", ["load.contact_link=2",
                                          "load.contact_distance=0.5"]))
    assert np.allclose(alone.eigenvalues, given.eigenvalues, rtol=1e-12, atol=0)
    assert [c.passed for c in alone.checks] == [c.passed for c in given.checks]
