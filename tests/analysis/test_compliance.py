"""A compliant base sensor: a spring-damper under the base, F_b the spring force."""

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.analysis.compliance import compliant_eigenvalues
from fts_analysis.analysis.linear import is_hurwitz
from fts_analysis.case.document import load_case
from fts_analysis.loops.compliant import compliant_loop
from tests.cli_runs import run_with_overrides

runner = CliRunner()
PLATE = ["sensor.base_mass=0.5", "sensor.base_inertia=0.01"]


def compliant(stiffness, preset="paper-L", extra=()):
    case = load_case(preset, [f"sensor.stiffness=[{stiffness!r}, {stiffness!r}, {stiffness!r}]",
                              *PLATE, *extra])
    loop = api.closed_loop(case)
    return case, loop, compliant_loop(case, loop)


def nearest_relative_errors(rigid, compliant_eigs):
    return np.array([np.min(np.abs(compliant_eigs - lam)) / abs(lam) for lam in rigid])


def test_stiff_sensor_eigenvalues_approach_the_rigid_ones():
    errors = []
    for stiffness in (1e6, 1e7, 1e8):
        _, loop, loop_on_sensor = compliant(stiffness)
        rigid = np.linalg.eigvals(loop.linearize_at_rest()[0])
        errors.append(nearest_relative_errors(rigid, compliant_eigenvalues(loop_on_sensor)))
    # at 1e7 N/m the admittance poles are within 1e-5 and every pole within 2%; the error
    # falls as 1/K: each decade of stiffness takes a decade off it
    slow = np.abs(np.linalg.eigvals(loop.linearize_at_rest()[0])) < 10
    assert errors[1][slow].max() < 1e-5 and errors[1].max() < 0.02
    assert errors[2].max() < errors[1].max() / 5 < errors[0].max() / 25
    # six more poles: the plate's three axes on their springs
    assert compliant_eigenvalues(loop_on_sensor).size == rigid.size + 6


def test_a_soft_sensor_destabilizes_the_loop_and_the_bound_is_reported():
    case, _, soft = compliant(300.0)
    assert not is_hurwitz(compliant_eigenvalues(soft))
    result = api.analyze(load_case("paper-L", ["sensor.stiffness=[1e7, 1e7, 1e7]", *PLATE]))
    lowest = result.extra["sensor"]["lowest_stiffness"]
    assert 300.0 < lowest[0] < 1e4
    checks = {c.name: c.passed for c in result.checks}
    assert checks["compliant_stable"] and checks["sensor_stiffness_margin"]
    _, _, above = compliant(lowest[0] * 1.05)
    _, _, below = compliant(lowest[0] * 0.95)
    assert is_hurwitz(compliant_eigenvalues(above))
    assert not is_hurwitz(compliant_eigenvalues(below))


def test_static_sag_carries_the_weight_and_f_b_is_the_spring_force():
    _, loop, on_sensor = compliant(1e5)
    rest = on_sensor.rest_state()
    g_b = loop.model.dynamics(loop.q0, np.zeros(3)).base_gravity
    np.testing.assert_allclose(on_sensor.measured_wrench(rest, np.zeros(3)), -g_b, atol=1e-9)
    # the rest state is an equilibrium to second order in the sag
    assert np.abs(on_sensor.rhs(0.0, rest, np.zeros(3))).max() < 1e-2


def test_simulation_on_a_stiff_sensor_matches_the_rigid_one():
    case = load_case("paper-L", ["sensor.stiffness=[1e7, 1e7, 1e7]", *PLATE,
                                 "sensor.damping=[100.0, 100.0, 1.0]", "load.duration=1.0"])
    on_sensor = api.simulate(case)
    rigid = api.simulate(load_case("paper-L", ["load.duration=1.0"]))
    assert on_sensor.success
    np.testing.assert_allclose(on_sensor.pose - on_sensor.x0, rigid.pose - rigid.x0, atol=2e-6)
    np.testing.assert_allclose(on_sensor.base_wrench[-1], rigid.base_wrench[-1], atol=1e-3)


def test_arm6_on_a_compliant_sensor_needs_more_target_inertia(tmp_path):
    """A finding kept visible: on an undamped sensor, the preset's 20 kg / 1 kg m^2 admittance
    lets a sensor mode (2400 rad/s) grow through the PD's damping of q_d'; the rigid-sensor
    inertia condition is not enough. 60 kg / 5 kg m^2 is stable on the same sensor."""
    stiff = "sensor.stiffness=[1e8, 1e8, 1e8, 1e7, 1e7, 1e7]"
    preset = api.analyze(load_case("arm6", [stiff])).extra["sensor"]
    heavier = api.analyze(load_case("arm6", [stiff, "impedance.inertia=[60.0, 60.0, 60.0, 5.0, "
                                             "5.0, 5.0]"])).extra["sensor"]
    assert not preset["stable"] and preset["max_real_eig"] > 10.0
    assert heavier["stable"]
    report = tmp_path / "sensor.html"
    out = runner.invoke(app, ["report", "paper-L", "--set", "sensor.stiffness=[1e7, 1e7, 1e7]",
                              *[a for p in PLATE for a in ("--set", p)], "--set",
                              "load.duration=0.5", "-o", str(report)])
    assert out.exit_code == 0, out.output
    assert "lowest stable sensor stiffness" in report.read_text()


@pytest.mark.parametrize(("overrides", "message"), [
    (["sensor.stiffness=[1e7, 1e7]", *PLATE], "case key 'sensor.stiffness' has 2 entries"),
    (["sensor.base_mass=0.5"], "case key 'sensor.stiffness' is missing"),
    (["sensor.stiffness=[1e7, 1e7, 1e7]"], "set sensor.base_mass and sensor.base_inertia > 0"),
    (["sensor.stiffness=[1e7, 1e7, -1.0]", *PLATE], "case key 'sensor.stiffness[2]'"),
])
def test_bad_sensor_sections_exit_2(overrides, message):
    out = run_with_overrides("analyze", "paper-L", overrides)
    assert out.exit_code == 2, out.output
    assert message in out.stderr
