"""The 1-DOF map's requirements (response_fidelity, decay_rate) and verdict, computed vectorised
from the Section III closed forms, against ``check`` (analyze) at the same parameters, and the
response error against an independent step response (scipy.signal) with the desired
impedance's critically damped step in closed form."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from scipy import signal
from typer.testing import CliRunner

from fts_analysis.analysis.one_dof_batch import (
    ErrorModes,
    one_dof_verdicts,
    requirement_values,
    response_errors,
)
from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import load_case
from fts_analysis.generated.section3_forms import FUNCTIONS
from fts_analysis.sweep.columns import VERDICT_CODES, judged_points, sweep_columns
from fts_analysis.sweep.evaluate import parse_grids
from fts_analysis.sweep.grid import parse_grid
from fts_analysis.sweep.points import evaluate_chunk

KEYS = ("impedance.inertia", "impedance.stiffness", "impedance.damping",
        "position_controller.p", "position_controller.damping_ratio")


def random_points(rng, count):
    """Points over wide ranges, with near-unstable ones (M_d just above M = 1 kg, light
    position-loop damping) and critically damped impedances (a double root)."""
    points = []
    for i in range(count):
        inertia = float(np.exp(rng.uniform(np.log(0.9), np.log(20.0))))
        if i % 5 == 0:
            inertia = 1.0 + float(rng.uniform(1e-3, 5e-2))
        stiffness = float(np.exp(rng.uniform(np.log(5.0), np.log(5e3))))
        zeta = 1.0 if i % 4 == 1 else float(rng.uniform(0.05, 3.0))
        damping = float(zeta * 2.0 * np.sqrt(inertia * stiffness))
        p = float(np.exp(rng.uniform(np.log(50.0), np.log(2e4))))
        points.append((inertia, stiffness, damping, p, float(rng.uniform(0.02, 2.0))))
    return np.array(points)


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_map_requirements_and_verdict_equal_check_at_random_points(variant):
    rng = np.random.default_rng(23 if variant == "basic" else 24)
    points = random_points(rng, 18)
    if variant == "basic":  # response error 0.2415 against 0.25: a thin margin
        points = np.vstack([points, [6.93, 437.0, 31.3, 2000.0, 0.7]])
    # not defined: M_d = M (1 kg), and K_d = P for (18): every check 0, the verdict fail
    points = np.vstack([points, [1.0, 300.0, 31.3, 2000.0, 0.7], [3.0, 800.0, 31.3, 800.0, 0.7]])
    doc = load_case("one-dof", [f"admittance.variant={variant}"]).document
    axes = tuple(parse_grid(f"{k}=1:2:2", doc) for k in KEYS)  # 5 axes: points given here
    rows = evaluate_chunk(doc, axes, points)
    columns, _ = sweep_columns(doc, axes)
    seen = {"pass": 0, "fail": 0, "unstable": 0, "thin": 0}
    for point, row in zip(points, rows):
        cell = dict(zip(columns, row))
        case = load_case("one-dof", [f"admittance.variant={variant}"]
                         + [f"{k}={v!r}" for k, v in zip(KEYS, point.tolist())])
        result = analyze(case)
        checks = {c.name: c for c in result.checks}
        for name in ("response_fidelity", "decay_rate"):
            assert bool(cell[name]) == (name in checks and checks[name].passed), (name, point)
        assert cell["verdict"] == VERDICT_CODES[result.verdict], point
        # the numbers behind the columns: check's, its 4001 samples' largest error to 1e-6;
        # the decay ratio to 1e-6 (check's eigenvalues of a double root, critical damping,
        # are good to sqrt(eps) only)
        values = dict(zip(("M_d", "K_d", "D_d", "P"), point[:4]))
        values.update(M=1.0, D=case.controller.d)
        verdict = one_dof_verdicts({k: np.array([v]) for k, v in values.items()}, variant)
        got = requirement_values(values, variant, verdict.max_real_eig, verdict.stable,
                                 case.load.duration)
        if "decay_rate" in checks:
            assert got.decay_ratio[0] == pytest.approx(checks["decay_rate"].values["ratio"],
                                                       rel=1e-6)
        error = checks.get("response_fidelity") and checks["response_fidelity"].values["error"]
        if error is None:
            assert np.isnan(got.response_error[0])
            seen["unstable"] += 1
        else:
            assert got.response_error[0] == pytest.approx(error, rel=1e-6, abs=1e-9)
            seen["pass" if result.verdict != "fail" else "fail"] += 1
            seen["thin"] += any(w.name.startswith("thin_") for w in result.warnings)
    if variant == "compensated":
        seen.pop("thin")
    assert min(seen.values()) > 0, seen  # every kind of point was met


def test_response_error_against_scipy_step_and_the_critically_damped_closed_form():
    """g(t) = x(t)/x_des(inf) - (1 - e^(-w t) (1 + w t)), x from scipy.signal's step of
    N(s)/Delta(s) (the generated closed forms), the desired impedance critically damped
    (w = sqrt(K_d / M_d), D_d = 2 sqrt(M_d K_d): its double root); the max over check's
    4001 samples from scipy's dense response (rel 1e-6)."""
    m, m_d, k_d, p = 1.0, 4.0, 400.0, 5000.0
    d_d, d = 2.0 * np.sqrt(m_d * k_d), 2.0 * 0.7 * np.sqrt(p * m)
    w = np.sqrt(k_d / m_d)
    horizon = max(3.0, 10.0 / w)
    t = np.linspace(0.0, horizon, 4001)
    for variant in ("basic", "compensated"):
        forms = FUNCTIONS[variant]
        args = (m, m_d, d_d, k_d, p, d)
        _, x = signal.step(signal.lti(forms["numerator"](*args), forms["characteristic"](*args)),
                           T=t)
        gap = np.abs(k_d * x - (1.0 - np.exp(-w * t) * (1.0 + w * t)))
        modes = ErrorModes(*(np.array([v]) for v in args), variant)
        assert modes.at(t[1234:1235])[0] == pytest.approx(
            k_d * x[1234] - (1.0 - np.exp(-w * t[1234]) * (1.0 + w * t[1234])), rel=1e-8)
        assert response_errors(modes, np.array([horizon]))[0] == pytest.approx(gap.max(),
                                                                               rel=1e-6)


def test_cli_one_dof_map_has_the_requirement_columns_and_a_verdict():
    result = CliRunner().invoke(app, ["sweep", "one-dof", "--grid",
                                      "impedance.inertia=2:8:50", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    columns = data["columns"]
    assert {"response_fidelity", "decay_rate", "verdict"} <= set(columns)
    verdicts = np.array(data["rows"])[:, columns.index("verdict")]
    assert set(verdicts.tolist()) <= {0.0, 1.0}  # continuous: a passing point warns
    assert "verdict of check" in data["verdict_scope"]


def test_a_stiffness_error_requirement_is_computed_and_others_go_point_by_point():
    doc = load_case("one-dof", ["requirements.max_stiffness_error=0.05"]).document
    axes = parse_grids(["position_controller.p=100:5000:5"], doc)
    assert not judged_points(doc, axes)
    columns, _ = sweep_columns(doc, axes)
    rows = evaluate_chunk(doc, axes, np.array([[a] for a in axes[0].values]))
    for p, row in zip(axes[0].values, rows):
        cell = dict(zip(columns, row))
        result = analyze(load_case("one-dof", ["requirements.max_stiffness_error=0.05",
                                               f"position_controller.p={float(p)!r}"]))
        checks = {c.name: c.passed for c in result.checks}
        assert bool(cell["stiffness_error"]) == checks["stiffness_error"]
        assert cell["verdict"] == VERDICT_CODES[result.verdict]
    sampled = load_case("one-dof", ["requirements.min_delay_margin=2"]).document
    assert judged_points(sampled, axes)


def test_the_late_envelope_bounds_the_error_on_the_late_samples():
    """_late_envelope, which lets the map skip the late samples of a point it bounds below
    the limit, against g on every one of check's samples after the first EARLY."""
    from fts_analysis.analysis.one_dof_batch import EARLY, STEP_SAMPLES, _late_envelope

    points = random_points(np.random.default_rng(25), 300)
    below = 0
    for variant in ("basic", "compensated"):
        values = dict(zip(("M_d", "K_d", "D_d", "P"), points[:, :4].T))
        values.update(M=np.ones(len(points)), D=2.0 * points[:, 4] * np.sqrt(points[:, 3]))
        verdict = one_dof_verdicts(values, variant)
        horizon = requirement_values(values, variant, verdict.max_real_eig, verdict.stable,
                                     3.0).horizon[verdict.stable]
        modes = ErrorModes(*(np.asarray(values[k])[verdict.stable]
                             for k in ("M", "M_d", "D_d", "K_d", "P", "D")), variant)
        fine = horizon / STEP_SAMPLES
        late = np.abs(modes.coarse(EARLY * fine, fine, STEP_SAMPLES - EARLY + 1)).max(axis=1)
        envelope = _late_envelope(modes, horizon)
        assert np.all(late <= envelope * (1.0 + 1e-9))
        below += int(np.sum(envelope < 0.25))
    assert below > 50  # the bound is tight enough to skip points' late samples
