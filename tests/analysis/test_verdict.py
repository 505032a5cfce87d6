"""The three verdicts (analysis/verdict.py): the warnings behind ``warn``, each held against a
second route: the sample-time limit against a nonlinear sampled run on each side of it, the
body-contact margin against the dense eigenvalues of the coupled loop on each side of it."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

import fts_analysis as fa
from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.contacts import contact_points
from fts_analysis.analysis.environment import _spring, rigid_coupling
from fts_analysis.analysis.verdict import slack, thin_margins
from fts_analysis.loops.build import closed_loop

runner = CliRunner()
PAPER_L_LIMIT = (1.0672e-3, 1.0688e-3)  # [s] the reference, by a bisection of |z|


@pytest.fixture(scope="module")
def paper_l():
    return json.loads(runner.invoke(app, ["check", "paper-L", "--json"]).stdout)


def test_paper_l_warns_of_sampling_and_body_contacts(paper_l):
    assert paper_l["verdict"] == "warn" and paper_l["passed"]
    names = [w["name"] for w in paper_l["warnings"]]
    assert names[:2] == ["sampling", "body_contacts"]
    seconds = paper_l["sample_time_limit"]["seconds"]
    low, high = PAPER_L_LIMIT
    assert low * 0.995 <= seconds <= high * 1.005
    assert f"{seconds * 1e3:.4g} ms" in paper_l["warnings"][0]["detail"]
    body = paper_l["warnings"][1]["values"]
    assert 120.0 <= body["margin"] <= 160.0 and body["required"] == 1000.0  # the elbow's


def test_check_exit_codes_follow_the_verdict():
    assert runner.invoke(app, ["check", "paper-L"]).exit_code == 0  # warn
    assert runner.invoke(app, ["check", "paper-L", "--strict"]).exit_code == 1
    strict = runner.invoke(app, ["check", "paper-L", "--set", "requirements.strict=true"])
    assert strict.exit_code == 1 and "verdict: WARN" in strict.stdout


def test_sampled_paper_l_fails_with_a_thin_sample_time_margin():
    out = runner.invoke(app, ["check", "paper-L", "--json", "--set",
                              "implementation.sample_time=0.001"])
    data = json.loads(out.stdout)
    assert out.exit_code == 1 and data["verdict"] == "fail"
    thin = [w for w in data["warnings"] if "sample_time_margin" in w["name"]]
    assert len(thin) == 1 and thin[0]["values"]["slack"] == pytest.approx(0.0678, abs=2e-3)
    assert "sampling" not in [w["name"] for w in data["warnings"]]


def _high_frequency_growth(period: float) -> float:
    """The run's second differences of x late in the run over early: > 1 where a mode grows."""
    case = fa.load_case("paper-L", [f"implementation.sample_time={period!r}"])
    run = fa.simulate(case)
    wiggle = np.abs(np.diff(run.pose[:, 0], 2))
    n = wiggle.size
    return float(wiggle[8 * n // 10:].max() / wiggle[n // 10:2 * n // 10].max())


def test_the_sample_time_limit_separates_settling_and_growing_nonlinear_runs(paper_l):
    seconds = paper_l["sample_time_limit"]["seconds"]
    assert _high_frequency_growth(0.9 * seconds) < 1.0  # the wiggle of the step dies out
    assert _high_frequency_growth(1.1 * seconds) > 2.0  # |z| = 1.0004: e^0.8 over 2.2 s


def _wiggle_rate(preset: str, period: float, duration: float) -> float:
    """The growth rate [1/s] of a sampled run's high-frequency content (the RMS of the second
    differences of the pose) between the windows (0.15, 0.45) and (D - 0.3, D) of the run."""
    case = fa.load_case(preset, [f"implementation.sample_time={period!r}",
                                 f"load.duration={duration!r}"])
    run = fa.simulate(case)
    t, wiggle = run.t[2:], np.diff(run.pose, 2, axis=0)

    def rms(low, high):
        inside = (t > low) & (t < high)
        return float(np.sqrt((wiggle[inside] ** 2).sum(axis=1).mean()))
    return float(np.log(rms(duration - 0.3, duration) / rms(0.15, 0.45))
                 / (duration - 0.45))


def test_panda_sample_time_limit_separates_decaying_and_growing_nonlinear_runs():
    """panda: the limit (0.45-0.50 ms) against the nonlinear sampled runs at 0.40 and 0.60 ms,
    where the one-period map's largest |z| gives ln|z| / T = -0.70 and +1.14 1/s (the runs'
    wiggle: -0.63 and +1.08 1/s, 1.2 s simulated each; allowed 0.35 1/s off)."""
    data = json.loads(runner.invoke(app, ["check", "panda", "--json"]).stdout)
    seconds = data["sample_time_limit"]["seconds"]
    assert 0.45e-3 <= seconds <= 0.50e-3
    assert 0.40e-3 < seconds < 0.60e-3
    assert _wiggle_rate("panda", 0.40e-3, 1.2) == pytest.approx(-0.70, abs=0.35)  # dies out
    assert _wiggle_rate("panda", 0.60e-3, 1.2) == pytest.approx(1.14, abs=0.35)  # grows


def test_the_body_margin_is_where_the_coupled_loop_loses_stability(paper_l):
    body = paper_l["warnings"][1]["values"]
    case = fa.load_case("paper-L")
    loop = closed_loop(case)
    point = next(c for c in contact_points(loop, 5) if c is not None and
                 f"link {c.link}, {c.distance:g} m" in body["point"])
    coupled = rigid_coupling(dataclasses.replace(loop, contact=point))
    direction = np.asarray(body["direction"])
    eigen = [coupled.eigenvalues_with(_spring(direction, k, loop.axes)) for k in
             (0.97 * body["margin"], 1.03 * body["margin"])]
    assert eigen[0].real.max() < 0 < eigen[1].real.max()


def test_slack_and_thin_margins_by_hand():
    fidelity = Check("response_fidelity", True, "", {"error": 0.15, "limit": 0.25})
    assert slack(fidelity) == pytest.approx(0.4)
    margin = Check("sample_time_margin", True, "", {"largest": 1.1e-3, "value": 1e-3})
    assert slack(margin) == pytest.approx(0.1)
    assert [w.name for w in thin_margins([fidelity, margin], 0.2)] == ["thin_sample_time_margin"]
    assert slack(Check("stable", True, "", {"max_real_eig": -1.0})) is None


def test_contacts_fail_under_gates_on_the_margin_alone():
    assert runner.invoke(app, ["contacts", "paper-L", "--fail-under", "100"]).exit_code == 0
    assert runner.invoke(app, ["contacts", "paper-L", "--fail-under", "1000"]).exit_code == 1


def test_an_unstable_loop_gets_no_contact_margins():
    out = runner.invoke(app, ["contacts", "paper-L", "--json", "--set",
                              "impedance.inertia=[0.05, 0.05, 0.05]"])
    data = json.loads(out.stdout)
    assert out.exit_code == 1 and data["points"] == [] and "not stable" in data["not_stable"]


def test_zero_length_segments_give_one_point_each():
    case = fa.load_case("panda")
    positions = [tuple(np.round(p["position"], 9)) for p in
                 fa.contact_map(case, 2).to_json_dict()["points"]]
    assert len(positions) == len(set(positions))
