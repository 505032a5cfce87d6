"""``contacts``: the map of the arm's body, against ``analyze`` at the same points."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.analysis.contacts import contact_map
from fts_analysis.case.document import load_case
from fts_analysis.plotting.contacts import contact_map_figure
from fts_analysis.report.panels import contacts_panel

runner = CliRunner()


def test_contacts_paper_l_cli(tmp_path):
    svg, table = tmp_path / "map.svg", tmp_path / "map.csv"
    out = runner.invoke(app, ["contacts", "paper-L", "--points", "2", "--json",
                              "--plot", str(svg), "--csv", str(table)])
    assert out.exit_code == 1  # body points that are not passive fail the map
    data = json.loads(out.stdout)
    verdicts = [p["verdict"] for p in data["points"]]
    assert len(verdicts) == 3 * 2 + 1
    assert verdicts == ["not-passive"] * 4 + ["passive"] * 3  # links 1, 2 | link 3, tip
    assert data["worst"].startswith("link 1")
    assert svg.read_text().lstrip().startswith("<?xml") and "<svg" in svg.read_text()
    rows = list(csv.reader(table.open()))
    assert rows[0][:5] == ["point", "x", "y", "z", "verdict"] and len(rows) == 8


def test_map_points_agree_with_analyze_at_the_same_contact():
    """The map's coarse scan and quick passivity test against analyze's full ones."""
    case = load_case("paper-L")
    result = contact_map(case, api.closed_loop(case), 2)
    for point in result.points[:2]:  # link 1 at 0.125 m and 0.375 m
        distance = float(point.label.split(", ")[1].split(" ")[0])
        full = api.analyze(load_case("paper-L", ["load.contact_link=1",
                                                 f"load.contact_distance={distance}"]))
        passive = next(c for c in full.checks if c.name == "passive")
        assert passive.passed == point.passive
        assert passive.values["min_hermitian_eig"] == pytest.approx(point.min_hermitian_eig,
                                                                    rel=1e-2)
        margin = full.extra["environment"]["margin"]["continuous"]["stiffness"]
        assert point.margin == pytest.approx(margin, rel=2e-2)
    # every point lies on the drawn arm: within 1e-12 m of a segment of the polyline
    arm = np.asarray(result.arm)
    for point in result.points:
        p = np.asarray(point.position)
        gaps = []
        for a, b in zip(arm[:-1], arm[1:]):
            s = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
            gaps.append(np.linalg.norm(a + s * (b - a) - p))
        assert min(gaps) < 1e-12


def test_contacts_arm6_runs_and_its_points_lie_on_the_segments():
    out = runner.invoke(app, ["contacts", "arm6", "--points", "1", "--json"])
    assert out.exit_code in (0, 1), out.output
    data = json.loads(out.stdout)
    assert len(data["points"]) == 6 + 1 and data["points"][-1]["label"] == "tip"
    arm = np.asarray(data["arm"])
    for point, start, end in zip(data["points"][:-1], arm[:-2], arm[1:-1]):
        assert np.allclose(point["position"], (start + end) / 2, atol=1e-9)


def test_contacts_plot_data_colours_every_point():
    from fts_analysis.plotting.contacts import COLOURS, contact_map_figure

    case = load_case("paper-L")
    result = contact_map(case, api.closed_loop(case), 1)
    figure = contact_map_figure(result)
    ax = figure.axes[0]
    drawn = sum(len(c.get_offsets()) for c in ax.collections) - 1  # minus the worst ring
    assert drawn == len(result.points)
    labels = ax.get_legend_handles_labels()[1]
    assert any("not passive" in label for label in labels) and len(COLOURS) == 3


@pytest.mark.parametrize("args, message", [(["--points", "0"], "--points = 0"),
                                           (["--plot", "map.txt"], "--plot 'map.txt'")])
def test_contacts_bad_options(args, message):
    out = runner.invoke(app, ["contacts", "paper-L", *args])
    assert out.exit_code == 2 and message in out.output


def test_report_shows_the_contact_map_with_its_worst_point():
    from fts_analysis.report.panels import contacts_panel

    case = load_case("paper-L")
    panel = contacts_panel(case, points=1)
    assert [r["verdict"] for r in panel["rows"]] == ["not-passive", "not-passive", "passive",
                                                     "passive"]
    assert "worst at link 1" in panel["summary"] and panel["figure"].startswith("<svg")
    assert contacts_panel(load_case("one-dof")) is None


def test_the_report_map_draws_the_points_contacts_prints_in_its_order():
    """The report's table and figure hold the points of `contacts` (same defaults), numbered
    in its order; each drawn number sits on its point, the base is marked and named."""
    case = load_case("paper-L")
    printed = json.loads(runner.invoke(app, ["contacts", "paper-L", "--json"]).stdout)
    labels = [p["label"] for p in printed["points"]]
    panel = contacts_panel(case)
    assert [r["point"] for r in panel["rows"]] == [f"{k}. {label}"
                                                   for k, label in enumerate(labels, start=1)]
    text = runner.invoke(app, ["contacts", "paper-L"]).stdout
    assert "   16  tip " in text and "    1    0.05 m from its joint" in text
    result = contact_map(case, api.closed_loop(case), 5)
    ax = contact_map_figure(result).axes[0]
    numbers = {t.get_text(): t.xy for t in ax.texts if t.get_text().isdigit()}
    assert len(numbers) >= 10
    for number, xy in numbers.items():
        np.testing.assert_allclose(xy, result.points[int(number) - 1].position, atol=1e-12)
    assert "base (force/torque sensor)" in ax.get_legend_handles_labels()[1]
    assert ax.get_title() == "x-y plane, base axes"
