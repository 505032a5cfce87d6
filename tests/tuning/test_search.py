"""tune against known optima: a 1-DOF problem solved by the Section III closed forms, the best
point of a grid of `check` over the same box, and itself on other executors."""

import os

import numpy as np
import pytest

from fts_analysis import analyze, load_case, tune
from fts_analysis.case.document import build_case
from fts_analysis.case.overrides import with_value
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import CaseError
from fts_analysis.tuning.objective import Goal
from fts_analysis.tuning.points import analysis_of

PAPER_L = ["implementation.sample_time=0.001"]
PAPER_FREE = ["position_controller.p[0]=300:50000", "position_controller.p[1]=300:50000"]
PAPER_LOG = ["position_controller.p[0]", "position_controller.p[1]"]


def one_dof_problem(budget=160, **options):
    """The stiffest target K_d the 1-DOF basic loop (13) carries within a 10 % stiffness
    error: maximising the stiffness error under requirements.max_stiffness_error = 0.1.
    The closed forms of Section III give the achieved stiffness K_d P / (K_d + P), so the
    error K_d / (K_d + P) grows with K_d, and the best design has K_d = P e / (1 - e); the
    target inertia is free too, and only M_d > M (inertia condition) passes."""
    case = load_case("one-dof", ["requirements.max_stiffness_error=0.1"])
    return case, tune(case, ["impedance.stiffness=10:2000", "impedance.inertia=0.5:10"],
                      ["impedance.stiffness"], maximize="stiffness_error", seed=3,
                      budget=budget, **options)


def test_the_one_dof_optimum_of_the_closed_forms_is_found():
    case, result = one_dof_problem()
    p, mass, limit = 5000.0, case.mass, 0.1
    assert case.controller.p == p
    best = dict(zip([f.label for f in result.free], result.best))
    assert result.found and result.evaluations <= 160
    assert best["impedance.stiffness"] == pytest.approx(p * limit / (1 - limit), rel=1e-3)
    assert result.objective == pytest.approx(limit, rel=1e-3)
    assert best["impedance.inertia"] > mass  # the inertia condition M_d > M of the basic loop
    assert "stiffness_error" in result.binding
    # the tuned case through check: the same design, verdict and stiffness error
    after = analyze(build_case(result.document))
    k_d = result.document["impedance"]["stiffness"]
    assert after.effective_stiffness == pytest.approx(k_d * p / (k_d + p), rel=1e-9)
    assert after.verdict == result.verdict


def test_the_same_seed_gives_the_same_result_on_processes_and_on_dask():
    distributed = pytest.importorskip("distributed")
    _, local = one_dof_problem(budget=60)
    _, pooled = one_dof_problem(budget=60, jobs=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        _, remote = one_dof_problem(budget=60, executor="dask",
                                    scheduler=cluster.scheduler_address)
    for other in (pooled, remote):
        assert other.best == local.best  # the same designs, evaluated in the same order
        assert other.evaluations == local.evaluations
        assert other.objective == pytest.approx(local.objective, rel=1e-12)


def stiffness_error_grid(count):
    """The best stiffness error of a count x count log grid of `check` over the paper-L box
    (each point through analyze; the stiffness error from the effective and the desired
    stiffness, as check's JSON gives them)."""
    doc = load_case("paper-L", PAPER_L).document
    best = np.inf
    for p0 in np.geomspace(300, 50000, count):
        for p1 in np.geomspace(300, 50000, count):
            point = with_value(with_value(doc, "position_controller", "p", 0, float(p0)),
                               "position_controller", "p", 1, float(p1))
            result = analyze(build_case(validate_document(point)), environment_margin=False,
                             contacts=False)
            if result.verdict == "fail":
                continue
            k_eff = np.diag(np.asarray(result.effective_stiffness))
            k_d = np.diag(np.asarray(result.desired_stiffness))
            best = min(best, float(np.max(np.abs(k_eff - k_d) / k_d)))
    return best


def paper_tune(budget):
    return tune(load_case("paper-L", PAPER_L), PAPER_FREE, PAPER_LOG,
                minimize="stiffness_error", seed=1, budget=budget)


def test_sampled_paper_l_beats_an_8_by_8_grid_of_check():
    result = paper_tune(200)
    assert result.found and result.evaluations <= 200
    assert result.objective <= stiffness_error_grid(8)


@pytest.mark.skipif(os.environ.get("FTS_ANALYZE_SLOW") != "1",
                    reason="slow (about 30 s): FTS_ANALYZE_SLOW=1; the 8 x 8 grid test is the "
                           "fast one of the same property")
def test_sampled_paper_l_beats_the_30_by_30_grid_of_check():
    result = paper_tune(600)
    assert result.found
    assert result.objective <= stiffness_error_grid(30)


def test_a_point_gets_the_checks_and_pass_or_fail_of_check():
    doc = load_case("paper-L", PAPER_L).document
    for p0, p1 in ((5000.0, 5000.0), (3800.0, 1500.0), (300.0, 40000.0)):
        point = with_value(with_value(doc, "position_controller", "p", 0, p0),
                           "position_controller", "p", 1, p1)
        quick = analysis_of(point, Goal("minimize", "stiffness_error"), strict=False)
        full = analyze(build_case(point))
        assert [(c.name, c.passed) for c in quick.checks] == [
            (c.name, c.passed) for c in full.checks]
        assert (quick.verdict == "fail") == (full.verdict == "fail")


def test_no_passing_design_is_reported_with_what_the_least_violating_one_violates():
    case = load_case("one-dof")
    result = tune(case, ["impedance.inertia=0.2:0.9"], budget=30, seed=0)
    assert not result.found and result.verdict == "fail"
    assert {"inertia_condition", "stable"} <= set(result.violated)
    assert 0.2 <= result.best[0] <= 0.9 and result.evaluations <= 30


@pytest.mark.parametrize("options, words", [
    ({"strict": True}, ["--strict", "continuous", "[implementation]"]),
    ({"minimize": "wobble"}, ["--minimize 'wobble'", "stiffness_error"]),
    ({"minimize": "stable", "maximize": "decay_rate"}, ["give one objective"]),
    ({"budget": 0}, ["--budget = 0"]),
])
def test_bad_searches_are_refused_before_searching(options, words):
    with pytest.raises(CaseError) as err:
        tune(load_case("one-dof"), ["impedance.inertia=2:9"], **options)
    for word in words:
        assert word in str(err.value)
