"""The first screen's summary: the closest requirement among checks that carry a limit."""

from fts_analysis.analysis.checks import Check
from fts_analysis.report.summary import closest_requirement


def test_closest_requirement_is_the_check_nearest_its_limit():
    checks = [Check("stable", True, "asymptotically stable", {"max_real_eig": -1.0}),
              Check("response_fidelity", True, "", {"error": 0.05, "limit": 0.25}),
              Check("decay_rate", True, "", {"ratio": 0.6, "limit": 0.5}),
              Check("drift", True, "", {"drift": 1e-4, "limit": 1e-3})]
    best = closest_requirement(checks)
    assert best["name"] == "decay_rate" and abs(best["use"] - 0.5 / 0.6) < 1e-12
    assert best["text"] == "ratio 0.6 (limit >= 0.5)"


def test_a_failing_requirement_is_the_closest_whatever_the_others():
    checks = [Check("decay_rate", True, "", {"ratio": 0.51, "limit": 0.5}),
              Check("stiffness_error", False, "", {"error": 0.3, "limit": 0.01}),
              Check("response_fidelity", True, "", {"error": 0.24, "limit": 0.25})]
    best = closest_requirement(checks)
    assert best["name"] == "stiffness_error" and not best["passed"]


def test_no_limits_no_requirement():
    assert closest_requirement([Check("stable", True, "", {"max_real_eig": -1.0}),
                                Check("passive", True, "", {})]) is None
    not_meaningful = Check("response_fidelity", False, "not meaningful",
                           {"error": None, "limit": 0.25})
    assert closest_requirement([not_meaningful]) is None
