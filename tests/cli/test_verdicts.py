"""Verdicts as promised: exit codes of every command, no meaningless numbers for unstable
loops, equilibria found by load continuation, the sweep's design verdict."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.case.document import load_case

runner = CliRunner()
UNSTABLE = ["--set", "impedance.inertia=0.8"]  # M_d < M: one-dof is unstable


@pytest.mark.parametrize(("args", "code"), [
    (["check", "one-dof"], 0),
    (["check", "one-dof", *UNSTABLE], 1),
    (["check", "paper-L", "--set", "implementation.sample_time=0.001"], 1),
    (["analyze", "one-dof"], 0),
    (["analyze", "one-dof", *UNSTABLE], 0),  # it ran; the verdict is printed, not gated
    (["analyze", "paper-L", "--set", "implementation.sample_time=0.001"], 0),
    (["bode", "one-dof", *UNSTABLE, "-o", "bode.svg"], 1),  # no achieved response to draw
    (["simulate", "one-dof", *UNSTABLE], 1),  # diverges
    (["simulate", "one-dof", "--set", "load.duration=0.5"], 0),
    (["sweep", "one-dof", *UNSTABLE, "--grid", "impedance.inertia=0.5:5:4"], 0),
    (["show", "one-dof"], 0),
    (["presets"], 0),
    (["version"], 0),
    (["check", "one-dof", "--set", "requirements.max_response_error=abc"], 2),
    (["analyze", "no-such-case"], 2),
])
def test_exit_codes(args, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = runner.invoke(app, args)
    assert out.exit_code == code, out.output
    assert "Traceback" not in out.output


@pytest.mark.parametrize(("args", "code", "verdict"), [
    (["one-dof"], 0, "WARN"),  # continuous: judged continuous only
    (["one-dof", "--strict"], 1, "WARN"),
    (["one-dof", "--set", "implementation.sample_time=0.001"], 0, "PASS"),
    (["one-dof", *UNSTABLE], 1, "FAIL"),
])
def test_report_exits_1_on_fail_and_still_writes_the_file(args, code, verdict, tmp_path):
    out_file = tmp_path / "r.html"
    out = runner.invoke(app, ["report", *args, "-o", str(out_file)])
    assert out.exit_code == code and f"({verdict})" in out.stdout
    assert out_file.is_file() and "</html>" in out_file.read_text()


def test_unstable_json_has_no_equilibrium_stiffness_or_achieved_response():
    out = runner.invoke(app, ["analyze", "one-dof", *UNSTABLE, "--json"])
    payload = json.loads(out.stdout)
    assert payload["stable"] is False
    assert payload["equilibrium"]["x"] is None and payload["equilibrium"]["x_d"] is None
    assert "not stable" in payload["equilibrium"]["reason"]
    assert payload["effective_stiffness"] is None
    assert payload["not_meaningful"] and "613.381" in payload["not_meaningful"]
    response = payload["frequency_response"]
    assert response["achieved"] is None and "not stable" in response["achieved_reason"]
    assert response["desired"]["magnitude_db"]


def test_unstable_text_says_not_meaningful():
    out = runner.invoke(app, ["analyze", "paper-H", "--set", "implementation.sample_time=0.001"])
    assert "equilibrium under F_ext = [1, 0, 0]: not meaningful" in out.stdout
    assert "effective stiffness: not meaningful" in out.stdout


def test_unstable_report_shows_no_equilibrium_table(tmp_path):
    out_file = tmp_path / "r.html"
    runner.invoke(app, ["report", "one-dof", *UNSTABLE, "-o", str(out_file)])
    text = out_file.read_text()
    assert 'class="equilibrium"' not in text and "Not meaningful: " in text
    assert "no achieved curve" in text  # in the Bode figure, where only (19) is drawn


@pytest.mark.parametrize("force", [
    [30.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [40.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # plain Newton from rest fails here: IK leaves reach
    [40.0, 0.0, -20.0, 0.0, 0.0, 0.0],
])
def test_arm6_equilibrium_equals_the_end_of_a_long_simulation(force):
    """Second route: the nonlinear simulation settled (slowest mode 4.8 1/s, 6 s)."""
    text = f"load.force=[{', '.join(repr(v) for v in force)}]"
    case = load_case("arm6", [text, "load.duration=6.0"])
    result = api.analyze(case)
    run = api.simulate(case, rtol=1e-10, atol=1e-12)
    assert run.success
    np.testing.assert_allclose(result.equilibrium["x"], run.final_offset, rtol=0, atol=1e-8)
    np.testing.assert_allclose(result.equilibrium["q"], run.states[-1, :6], rtol=0, atol=1e-8)


def test_continuation_failure_names_the_fraction_reached():
    """A load the arm cannot hold is bad input (exit 2, naming load.force), and the message
    says how far the continuation got."""
    out = runner.invoke(app, ["analyze", "arm6", "--set",
                              "load.force=[400.0, 0.0, -20.0, 0.0, 0.0, 0.0]"])
    assert out.exit_code == 2 and "load.force" in out.stderr
    assert "load continuation stopped at 0.3" in out.stderr


def test_sweep_design_gets_its_own_verdict_and_the_jq_gate_fails_it():
    grid = ["--grid", "impedance.inertia=2:5:10", "--json"]
    bad = json.loads(runner.invoke(app, ["sweep", "one-dof", *UNSTABLE, *grid]).stdout)
    design = bad["design"]
    assert design["passed"] is False and "inertia_condition" in design["failed_checks"]
    # the README's gate: .design.distance == null or .design.distance > 0.1 -> false
    assert design["distance"] == 0.0
    good = json.loads(runner.invoke(app, ["sweep", "one-dof", *grid]).stdout)["design"]
    assert good["passed"] is True and good["distance"] is None


def test_sampled_report_shows_the_z_plane_sampled_bode_and_discrete_step(tmp_path):
    out_file = tmp_path / "s.html"
    out = runner.invoke(app, ["report", "paper-L", "--set", "implementation.sample_time=0.001",
                              "--set", "load.duration=1.0", "-o", str(out_file)])
    assert out.exit_code == 1  # response_fidelity and decay_rate fail
    text = out_file.read_text()
    for anchor in ('id="z-plane-1"', 'id="sampled-bode-1"', 'id="discrete-step-1"'):
        assert anchor in text
    z_plane = text.split('id="z-plane-1"')[1].split("</div>")[0]
    assert "unit circle |z| = 1" in z_plane and "sampled loop z" in z_plane
    assert "Pole map of the ideal continuous loop" in text
    assert "up to Nyquist (3141.59 rad/s)" in text
    assert "<td class=\"num\">0.999801</td>" in text  # the largest |z| in the z table


def test_sampled_frequency_response_is_the_discrete_transfer_function():
    """Second route: python-control's sampled system (c2d of nothing: the same Phi, Gamma)
    evaluated at e^{jwT}, against the closed-form desired admittance at DC."""
    control = pytest.importorskip("control")
    from fts_analysis.analysis.response import loop_models

    case = load_case("one-dof", ["implementation.sample_time=0.001"])
    result = api.analyze(case)
    response = result.sampled_frequency_response
    loop = api.closed_loop(case)
    _, running = loop_models(loop, case, *loop.linearize_at_rest())
    sys = control.ss(running.a, running.b, running.c, np.zeros((1, 1)), 0.001)
    expected = np.array([sys(np.exp(1j * w * 0.001)) for w in response.omega]).reshape(-1)
    np.testing.assert_allclose(response.achieved[:, 0], expected, rtol=1e-9)
    assert response.omega[-1] == pytest.approx(np.pi / 0.001)
    # at low frequency the sampled loop's compliance is the static one, 1/98.04 m/N
    assert abs(response.achieved[0, 0]) == pytest.approx(1 / 98.0392, rel=1e-3)


def test_set_overrides_read_override_in_show_and_report(tmp_path):
    shown = runner.invoke(app, ["show", "paper-L", "--set", "impedance.inertia=[6.0, 5.0, 5.0]"])
    assert '"impedance.inertia" = "override (--set)"' in shown.stdout
    assert '"impedance.damping" = "paper, Table III"' in shown.stdout  # the others keep theirs
    out_file = tmp_path / "r.html"
    runner.invoke(app, ["report", "one-dof", "--set", "impedance.inertia=6.0", "-o",
                        str(out_file)])
    row = out_file.read_text().split("<code>impedance.inertia</code>")[1].split("</tr>")[0]
    assert "override (--set)" in row


def test_paper_report_labels_figs_7_and_8_as_28():
    from fts_analysis.report.panels import PAPER_SECTIONS

    for title, preset, overrides in PAPER_SECTIONS:
        case = load_case(preset, overrides)
        if "(28)" in title:
            assert case.variant == "compensated" and "(28)" in case.name
            assert "(24)" not in case.name
