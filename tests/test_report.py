"""HTML reports: valid HTML5, every table and figure filled, self-contained, deterministic."""

import os
import re
from pathlib import Path

import html5lib
import pytest
from typer.testing import CliRunner

from fts_analyze.cli import app
from tests.browser import chromium, page_problems

runner = CliRunner()
GOLD = Path(__file__).parent / "gold" / "one-dof-report.html"
TIMESTAMP = re.compile(r'<p class="meta" id="generated">Generated at [^<]*</p>')
NS = {"h": "http://www.w3.org/1999/xhtml", "svg": "http://www.w3.org/2000/svg"}


def render(tmp_path, monkeypatch, *args, name="report.html"):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["report", *args, "-o", name])
    assert result.exit_code == 0, result.output
    return (tmp_path / name).read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def paper_html(tmp_path_factory):
    folder = tmp_path_factory.mktemp("paper")
    out = folder / "paper.html"
    result = runner.invoke(app, ["report", "paper", "-o", str(out)])
    assert result.exit_code == 0, result.output
    return out


def parse_strict(text: str):
    return html5lib.HTMLParser(strict=True, namespaceHTMLElements=True).parse(text)


def test_paper_report_is_valid_html5(paper_html):
    parse_strict(paper_html.read_text(encoding="utf-8"))  # raises on any parse error


def test_paper_report_has_every_table_and_figure_filled(paper_html):
    tree = parse_strict(paper_html.read_text(encoding="utf-8"))
    sections = tree.findall(".//h:section", NS)
    assert len(sections) == 5  # Section III twice, Figs. 6, 7, 8
    for section in sections:
        for table in ("parameters", "checks", "eigenvalues", "equilibrium", "simulation"):
            found = [t for t in section.iter(f"{{{NS['h']}}}table") if t.get("class") == table]
            assert found, table
            rows = found[0].findall(".//h:tbody/h:tr", NS)
            assert rows and all(cell.text or len(cell) for row in rows
                                for cell in row.findall("h:td", NS)), table
        figures = [d for d in section.iter(f"{{{NS['h']}}}div") if d.get("class") == "figure"]
        assert len(figures) == 3  # pole map, Bode, step response
        for figure in figures:
            svg = figure.find("svg:svg", NS)
            assert svg is not None and len(list(svg.iter(f"{{{NS['svg']}}}path"))) > 20
    eigen_rows = [len(t.findall(".//h:tbody/h:tr", NS)) for t in tree.iter(f"{{{NS['h']}}}table")
                  if t.get("class") == "eigenvalues"]
    assert eigen_rows == [4, 4, 12, 12, 12]  # the 1-DOF loop twice, gains L, L, H


def test_paper_report_is_self_contained(paper_html):
    text = paper_html.read_text(encoding="utf-8")
    assert "<script" not in text and "<link" not in text and "@import" not in text
    for attribute in re.findall(r'(?:href|src)="([^"]*)"', text):
        assert attribute.startswith("#"), attribute  # only in-page references (SVG clip paths)
    for reference in re.findall(r'href="#([^"]*)"', text):
        assert f'id="{reference}"' in text


@pytest.mark.skipif(chromium() is None, reason="Chromium cannot be had on this machine")
def test_paper_report_opens_in_chromium_without_errors(paper_html):
    assert page_problems(str(paper_html)) == []


def test_case_report_matches_the_gold_file(tmp_path, monkeypatch):
    text = TIMESTAMP.sub("<!-- timestamp -->", render(tmp_path, monkeypatch, "one-dof"))
    assert TIMESTAMP.search(render(tmp_path, monkeypatch, "one-dof", name="again.html"))
    if os.environ.get("FTS_UPDATE_GOLD"):
        GOLD.write_text(text, encoding="utf-8")
    assert text == GOLD.read_text(encoding="utf-8"), "rerun with FTS_UPDATE_GOLD=1 if intended"


def test_two_renders_differ_only_in_the_timestamp(tmp_path, monkeypatch):
    first = render(tmp_path, monkeypatch, "one-dof")
    second = render(tmp_path, monkeypatch, "one-dof")
    assert TIMESTAMP.sub("", first) == TIMESTAMP.sub("", second)
    assert len(TIMESTAMP.findall(first)) == 1


def test_failing_check_is_shown_at_the_top_in_words_and_colour(tmp_path, monkeypatch):
    text = render(tmp_path, monkeypatch, "one-dof", "--set", "impedance.inertia=0.5")
    tree = parse_strict(text)
    top = next(d for d in tree.iter(f"{{{NS['h']}}}div") if d.get("id") == "verdict")
    assert "fail" in top.get("class").split()
    words = "".join(top.itertext())
    assert "FAIL" in words and "inertia_condition" in words and "M_d = 0.5 kg <= M = 1 kg" in words
    assert ".fail { background: #fbe3e3; color: #8b1a1a" in text


def test_case_name_with_html_characters_is_escaped(tmp_path, monkeypatch):
    name = '<script>alert("x")</script> & <b>bold</b>'
    text = render(tmp_path, monkeypatch, "one-dof", "--set", f"name='{name}'")
    assert "<script>" not in text and "<b>bold</b>" not in text
    assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt; &amp; &lt;b&gt;bold&lt;/b&gt;" in text


def test_bad_report_requests_exit_2_and_write_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["report", "one-dof", "-o", "r.pdf"])
    assert result.exit_code == 2 and "expected a file ending in .html" in result.stderr
    result = runner.invoke(app, ["report", "one-dof", "-o", "r.html", "--set", "robot.mass=0"])
    assert result.exit_code == 2 and list(tmp_path.iterdir()) == []


def test_templates_are_found_through_the_package():
    import jinja2

    loader = jinja2.PackageLoader("fts_analyze", "templates")  # what render_report uses
    assert "report.html.j2" in loader.list_templates()


@pytest.mark.skipif(chromium() is None, reason="Chromium cannot be had on this machine")
def test_the_browser_check_sees_errors_and_foreign_requests(tmp_path):
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><head><title>x</title></head><body>'
                    f'<img src="file://{tmp_path}/missing.png" alt="">'
                    '<script>console.error("boom")</script></body></html>')
    problems = " | ".join(page_problems(str(page)))
    assert "boom" in problems and "missing.png" in problems


SWEEP_CASE = """kind = "one-dof"
name = "mass with feasibility maps"
[robot]
mass = 1.0
[impedance]
inertia = 5.0
damping = 31.3
stiffness = 100.0
[position_controller]
p = 5000.0
damping_ratio = 0.7
[admittance]
variant = "compensated"

[[sweeps]]
grid = ["impedance.inertia=0.2:5:25", "impedance.stiffness=10:1e4:20"]
log = ["impedance.stiffness"]

[[sweeps]]
title = "Target inertia alone"
grid = ["impedance.inertia=0.2:5:25"]
"""


def test_case_file_sweeps_appear_as_feasibility_maps(tmp_path, monkeypatch):
    (tmp_path / "case.toml").write_text(SWEEP_CASE)
    text = render(tmp_path, monkeypatch, "case.toml")
    tree = parse_strict(text)
    tables = [t for t in tree.iter(f"{{{NS['h']}}}table") if t.get("class") == "sweep"]
    assert len(tables) == 2
    for table in tables:
        counts = [[c.text for c in row.findall("h:td", NS)]
                  for row in table.findall(".//h:tbody/h:tr", NS)]
        assert counts and all(int(row[2]) in (500, 25) for row in counts)  # 25 x 20, 25
        assert all(0 < int(row[1]) <= int(row[2]) for row in counts)
    figures = [d for d in tree.iter(f"{{{NS['h']}}}div")
               if d.get("class") == "figure" and d.get("id", "").startswith("sweep-")]
    assert [f.get("id") for f in figures] == ["sweep-1-1", "sweep-1-2"]
    assert all(f.find("svg:svg", NS) is not None for f in figures)
    assert "M_d = M" in text and "K_d = P" in text  # the paper's boundaries are named
    assert "Target inertia alone" in text


def test_bad_sweep_in_a_case_file_exits_2(tmp_path, monkeypatch):
    (tmp_path / "case.toml").write_text(SWEEP_CASE.replace("0.2:5:25\"]", "0.2:5:0\"]"))
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["report", "case.toml", "-o", "r.html"])
    assert result.exit_code == 2
    assert "case key 'sweeps[1]': --grid 'impedance.inertia=0.2:5:0': count = 0" in result.stderr
    assert not (tmp_path / "r.html").exists()
