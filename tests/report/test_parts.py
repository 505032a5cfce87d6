"""Report sections in parts (fts_analysis/report/parts.py): the pooled route gives the serial one's
report, byte for byte, and keeps a run only where the serial route would have made one."""

import pytest

from fts_analysis.case.document import load_case
from fts_analysis.report.parts import SectionSpec, compute_sections
from fts_analysis.report.sections import render_report

NOT_BUILT = ["admittance.variant=compensated", "impedance.stiffness=[1e7, 1e7, 1e7]"]


def final_x(runs: dict) -> dict:
    """A follow-up of two sections' runs (module level: the pool pickles it by name)."""
    return {i: float(run.pose[-1, 0]) for i, run in runs.items()}


@pytest.fixture(scope="module")
def specs():
    short = ["load.duration=0.3"]
    return [SectionSpec(load_case("paper-L", short), "planar (24)", "section-1", "paper-L"),
            SectionSpec(load_case("paper-L", NOT_BUILT), "not built", "section-2", "paper-L"),
            SectionSpec(load_case("one-dof"), None, "section-3", "one-dof")]


@pytest.fixture(scope="module")
def both(specs):
    followups = (((0, 2), final_x, "x"), ((0, 1), final_x, "with the unbuilt loop"))
    serial = compute_sections(specs, jobs=1, followups=followups)
    calls = []
    pooled = compute_sections(specs, jobs=2, followups=followups,
                              progress=lambda *args: calls.append(args))
    return serial, pooled, calls


def test_pooled_sections_render_the_serial_report(both):
    (serial, _), (pooled, _), _ = both
    pages = [render_report("t", sections, "cmd", "0", "now") for sections in (serial, pooled)]
    assert pages[0] == pages[1]
    assert [s.anchor for s in pooled] == ["section-1", "section-2", "section-3"]


def test_a_loop_that_is_not_built_has_no_run_and_its_report_renders(both):
    (serial, _), (pooled, _), _ = both
    for sections in (serial, pooled):
        assert sections[1].run is None and sections[1].simulation is None
        assert "poles" not in sections[1].figures and not sections[1].passed
        assert sections[0].run is not None and "step" in sections[0].figures


def test_followups_see_the_runs_of_their_sections_only(both):
    (serial, found), (pooled, pooled_found), calls = both
    expected = {0: float(serial[0].run.pose[-1, 0]), 2: float(serial[2].run.pose[-1, 0])}
    assert found == pooled_found == {"x": expected}  # none where a member shows no run
    assert calls[0][:2] == (0, 3) and [c[0] for c in calls[1:]] == [1, 2, 3]


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_failing_run_raises_its_own_error_on_both_routes(jobs, monkeypatch):
    from fts_analysis.errors import CaseError

    def refuse(case, *args, **kwargs):
        raise CaseError("load.duration: refused by the test")

    monkeypatch.setattr("fts_analysis.report.parts.simulate", refuse)  # forked workers inherit it
    with pytest.raises(CaseError, match="refused by the test"):
        compute_sections([SectionSpec(load_case("one-dof"))], jobs=jobs)


def test_an_error_in_a_worker_reaches_the_caller_with_its_key(monkeypatch):
    from fts_analysis.errors import CaseError

    def refuse(case, *args, **kwargs):
        raise CaseError("impedance.inertia: refused by the test", "impedance.inertia")

    monkeypatch.setattr("fts_analysis.report.parts.analyze", refuse)
    with pytest.raises(CaseError, match="refused by the test") as raised:
        compute_sections([SectionSpec(load_case("one-dof"))], jobs=2)
    assert raised.value.key == "impedance.inertia"
