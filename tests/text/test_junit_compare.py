"""check --junit (validated against a JUnit XSD) and compare BASE NEW (issue 27)."""

import json
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.analysis.checks import Check
from fts_analysis.text.junit import junit_xml

xmlschema = pytest.importorskip("xmlschema")
runner = CliRunner()
SCHEMA = Path(__file__).parents[1] / "data" / "junit.xsd"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ci")
    out = {}
    for label, period in (("fast", "0.0005"), ("slow", "0.001")):
        junit, result = folder / f"{label}.xml", folder / f"{label}.json"
        run = runner.invoke(app, ["check", "paper-L", "--set",
                                  f"implementation.sample_time={period}", "--json",
                                  "--junit", str(junit)])
        result.write_text(run.stdout)
        out[label] = (run.exit_code, junit, result)
    return out


def test_junit_of_sampled_paper_l_has_a_failing_response_fidelity(results):
    code, junit, _ = results["slow"]
    assert code == 1
    xmlschema.XMLSchema(str(SCHEMA)).validate(str(junit))
    cases = {c.get("name"): c for c in ElementTree.parse(junit).iter("testcase")}
    assert cases["response_fidelity"].find("failure") is not None
    assert cases["stable"].find("failure") is None
    checks = json.loads(Path(results["slow"][2]).read_text())["checks"]
    assert set(cases) == {c["name"] for c in checks}
    suite = ElementTree.parse(junit).getroot().find("testsuite")
    assert int(suite.get("failures")) == sum(not c["passed"] for c in checks)


@dataclass(frozen=True)
class _WithWarnings:
    """A result as issue 23 shapes it: checks and a ``warnings`` list."""

    checks: tuple
    warnings: list


def test_warnings_become_system_out_and_the_document_stays_valid(tmp_path):
    result = _WithWarnings((Check("stable", True, "ok"), Check("passive", False, "no")),
                           [{"name": "thin_margin", "detail": "margin 2 %", "values": {}}])
    path = tmp_path / "w.xml"
    path.write_bytes(junit_xml([("case", result)]))
    xmlschema.XMLSchema(str(SCHEMA)).validate(str(path))
    assert "thin_margin: margin 2 %" in ElementTree.parse(path).find(".//system-out").text


def test_compare_names_the_sample_time_margin_and_exits_1(results):
    _, _, fast = results["fast"]
    _, _, slow = results["slow"]
    run = runner.invoke(app, ["compare", str(fast), str(slow)])
    assert run.exit_code == 1
    assert "sample_time_margin.margin" in run.stdout and "REGRESSION: decay_rate" in run.stdout
    same = runner.invoke(app, ["compare", str(slow), str(slow)])
    assert same.exit_code == 0 and "no regression" in same.stdout
    better = runner.invoke(app, ["compare", str(slow), str(fast), "--json"])
    data = json.loads(better.stdout)
    assert better.exit_code == 0 and not data["regressed"] and data["better"]
    # the margin's relative change, from the two results themselves
    a, b = (json.loads(Path(p).read_text()) for p in (fast, slow))
    margin = [next(c for c in r["checks"] if c["name"] == "sample_time_margin")["values"]
              ["margin"] for r in (a, b)]
    row = next(r for r in json.loads(runner.invoke(app, ["compare", str(fast), str(slow),
                                                         "--json"]).stdout)["worse"]
               if r["check"] == "sample_time_margin")
    assert row["relative_change"] == pytest.approx((margin[1] - margin[0]) / margin[0],
                                                   rel=1e-12)


def test_a_big_tolerance_hides_the_margins_but_not_the_verdict(results):
    run = runner.invoke(app, ["compare", str(results["fast"][2]), str(results["slow"][2]),
                              "--tolerance", "10"])
    assert run.exit_code == 1 and "WORSE" not in run.stdout


def test_compare_refuses_a_file_that_is_not_a_result(tmp_path):
    bad = tmp_path / "x.json"
    bad.write_text("[1, 2]")
    run = runner.invoke(app, ["compare", str(bad), str(bad)])
    assert run.exit_code == 2
