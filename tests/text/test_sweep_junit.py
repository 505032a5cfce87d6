"""sweep --junit: one testcase per check over the grid, failed where the check fails at any
point; the counts against the closed form of (13): the basic 1-DOF loop is stable exactly
where M_d > M (Section III)."""

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

xmlschema = pytest.importorskip("xmlschema")
runner = CliRunner()
SCHEMA = Path(__file__).parents[1] / "data" / "junit.xsd"


def _sweep(tmp_path, grid):
    path = tmp_path / "sweep.xml"
    run = runner.invoke(app, ["sweep", "one-dof", "--grid", grid, "--quiet",
                              "--junit", str(path)])
    assert run.exit_code == 0, run.output
    xmlschema.XMLSchema(str(SCHEMA)).validate(str(path))
    return ElementTree.parse(path).getroot()


def test_failures_are_counted_per_check_against_the_closed_form(tmp_path):
    root = _sweep(tmp_path, "impedance.inertia=0.25:3:12")
    m_d = np.linspace(0.25, 3.0, 12)
    unstable = int((m_d <= 1.0).sum())  # M = 1 kg in the one-dof preset
    cases = {c.get("name"): c for c in root.iter("testcase")}
    assert cases["positive_gains"].find("failure") is None
    failure = cases["stable"].find("failure")
    assert failure.get("message") == f"stable fails at {unstable} of 12 grid points"
    passive = cases["passive"].find("failure").get("message")
    assert passive.startswith(f"passive fails at {unstable} ")
    suite = root.find("testsuite")
    assert int(suite.get("tests")) == len(cases)
    assert int(suite.get("failures")) == sum(c.find("failure") is not None
                                             for c in cases.values())
    out = suite.find("system-out").text
    assert f"12 points, {12 - unstable} pass every check" in out
    assert "impedance.inertia=" in out.splitlines()[1]


def test_a_grid_where_every_check_holds_has_no_failure(tmp_path):
    root = _sweep(tmp_path, "impedance.inertia=2:8:5")
    assert root.get("failures") == "0"
    assert all(c.find("failure") is None for c in root.iter("testcase"))
