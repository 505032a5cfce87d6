"""HTML reports: valid HTML5, every table and figure filled, self-contained, deterministic."""

import os
import re
from pathlib import Path

import html5lib
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from tests.browser import (
    BROKEN_LINKS,
    chromium,
    open_page,
    overlapping_texts,
    page_problems,
    pdf_headings,
    print_pdf,
    svg_text_sizes,
)

runner = CliRunner()
GOLD = Path(__file__).parents[1] / "gold" / "one-dof-report.html"
TIMESTAMP = re.compile(r'<p class="meta" id="generated">Generated at [^<]*</p>')
ENVIRONMENT = re.compile(r'<table class="environment">.*?</table>', re.S)  # versions vary by host
REVISION = re.compile(r'<span class="revision">[^<]*</span>')  # the commit the code is
# LSODA's count of right-hand sides moves with round-off (376 on the machine that wrote the gold
# file, 374 on an AMD EPYC under every OpenBLAS kernel; 371-378 under loads F (1 + k 1e-14)):
# scrubbed, as the timestamp is.
SOLVER_COUNT = re.compile(r"\d+ right-hand-side evaluations")
NUMBER = re.compile(r"(?<![\w.#])([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)(?![\w.])")
FIGURE = re.compile(r"<svg\b.*?</svg>", re.S)
# [pt] figure coordinates: the step response is integrated to rtol 1e-7, so another step sequence
# (another BLAS kernel's round-off) moves a plotted point by about 1e-7 of its axis, at most
# 6e-5 pt in a 561.6 pt tall figure; measured 1e-6 to 3e-6 pt (the sixth printed decimal) over
# those loads. 1e-3 pt (0.35 um on paper) is 17 times that bound; numbers outside the figures
# may move by one unit in their last printed digit (a value on a rounding boundary).
FIGURE_TOLERANCE = 1e-3
NEEDS_CHROMIUM = pytest.mark.skipif(chromium() is None,
                                    reason="Chromium cannot be had on this machine")
MIN_TEXT_PX = 9.0  # smallest rendered figure text at 1280 px width
MIN_ROOM_BELOW_HEADING = 48.0  # [pt] from a heading's top to the page's bottom margin
NS = {"h": "http://www.w3.org/1999/xhtml", "svg": "http://www.w3.org/2000/svg"}


def render(tmp_path, monkeypatch, *args, name="report.html", code=0):
    """The report's text; ``code`` is the exit code expected (1: the verdict fails)."""
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["report", *args, "-o", name])
    assert result.exit_code == code, result.output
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
    sections = [s for s in tree.findall(".//h:section", NS) if s.get("class") == "design"]
    assert len(sections) == 5  # Section III twice, Figs. 6, 7, 8
    for section in sections:
        for table in ("parameters", "checks", "eigenvalues", "equilibrium", "simulation"):
            found = [t for t in section.iter(f"{{{NS['h']}}}table") if t.get("class") == table]
            assert found, table
            rows = found[0].findall(".//h:tbody/h:tr", NS)
            assert rows and all(cell.text or len(cell) for row in rows
                                for cell in row.findall("h:td", NS)), table
        figures = list(section.iter(f"{{{NS['h']}}}figure"))
        maps = [d for d in figures if d.get("id", "").startswith("contacts-")]
        assert len(figures) - len(maps) == 3  # pole map, Bode, step response (+ contact map)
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


@NEEDS_CHROMIUM
def test_paper_report_opens_in_chromium_without_errors(paper_html):
    assert page_problems(str(paper_html)) == []


@NEEDS_CHROMIUM
def test_paper_report_first_screen_figures_and_print_layout_in_chromium(paper_html):
    with open_page(str(paper_html), width=1280) as page:
        summary_rows = page.evaluate("document.querySelectorAll('#summary tbody tr').length")
        contents = page.evaluate("document.querySelectorAll('#contents li a').length")
        summary_top = page.evaluate(
            "document.getElementById('summary').getBoundingClientRect().top")
        broken = page.evaluate(BROKEN_LINKS + "('#contents')") + \
            page.evaluate(BROKEN_LINKS + "('#summary')")
        sizes = svg_text_sizes(page)
        overlaps = overlapping_texts(page)
        pdf = print_pdf(page)
    assert summary_rows == 5 and contents >= 8 and broken == []
    assert summary_top < 900  # on the first screen
    assert len(sizes) > 500
    small = [(text, round(size, 2)) for text, size in sizes if size < MIN_TEXT_PX]
    assert small == [], small[:10]
    assert overlaps == [], overlaps[:10]
    headings = pdf_headings(pdf)
    assert len(headings) >= 30  # h1, h2 and h3 of every section, in the PDF's outline
    stranded = [h for h in headings if h["y"] - 36.0 < MIN_ROOM_BELOW_HEADING]
    assert stranded == []


@NEEDS_CHROMIUM
def test_the_overlap_check_sees_labels_on_top_of_each_other(tmp_path):
    page_file = tmp_path / "overlap.html"
    page_file.write_text(
        "<!DOCTYPE html><html><head><title>x</title></head><body><figure class='figure' id='f'>"
        "<svg width='300' height='100'><text x='10' y='50'>frequency [rad/s]</text>"
        "<text x='40' y='55'>x / F_x: phase</text><text x='10' y='90'>apart</text></svg>"
        "</figure></body></html>")
    with open_page(str(page_file)) as page:
        assert overlapping_texts(page) == [["f", "frequency [rad/s]", "x / F_x: phase"]]


@NEEDS_CHROMIUM
def test_the_print_check_sees_a_heading_alone_at_a_page_end(tmp_path):
    # A4 less 0.5 in margins is 1027 CSS px tall: the heading ends at 1000 px, its block
    # cannot follow on the same page, and nothing keeps the two together
    page_file = tmp_path / "stranded.html"
    page_file.write_text(
        "<!DOCTYPE html><html><head><title>x</title><style>body, h1, h3 { margin: 0; }"
        " h1, h3 { height: 40px; line-height: 20px; } h3 { height: 20px; }"
        " .big { height: 600px; break-inside: avoid; background: #eee; }</style></head><body>"
        "<h1>Start</h1><div style='height: 940px'></div><h3>Stranded</h3>"
        "<div class='big'></div></body></html>")
    with open_page(str(page_file)) as page:
        headings = pdf_headings(print_pdf(page))
    low = {h["title"]: h for h in headings if h["y"] - 36.0 < MIN_ROOM_BELOW_HEADING}
    assert list(low) == ["Stranded"] and low["Stranded"]["page"] == 1


@pytest.mark.parametrize("value, label", [(1e-2, "10⁻²"), (1.0, "10⁰"), (1e4, "10⁴"),
                                          (-1000.0, "−10³"), (0.0, "0"), (2000.0, "2×10³"),
                                          (-0.05, "−5×10⁻²")])
def test_log_tick_labels_are_matplotlibs_own_as_plain_text(value, label):
    from matplotlib.ticker import LogFormatterSciNotation

    from fts_analysis.plotting.style import power_of_ten

    # matplotlib's mathtext label, e.g. $\mathdefault{-5\times10^{-2}}$, written out by hand
    mathtext = LogFormatterSciNotation(labelOnlyBase=False)(value)
    body = mathtext.removeprefix("$\\mathdefault{").removesuffix("}$").replace("\\times", "×")
    power = re.fullmatch(r"(.*)10\^\{(-?\d+)\}", body)
    if power:
        body = (power[1] + "10" + power[2].translate(str.maketrans("-0123456789",
                                                                   "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")))
    assert power_of_ten(value) == label == body.replace("-", "−", 1)


def last_digit(token: str) -> float:
    """The value of one unit in the last printed digit of a number ("0.0216": 1e-4)."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def report_differences(text: str, gold: str) -> list[str]:
    """Where text and gold differ beyond round-off: every character outside numbers must be
    the same; a number may differ by one unit in its last printed digit (a value on a rounding
    boundary), and a figure's coordinate by FIGURE_TOLERANCE."""
    def pieces(html):
        figures = FIGURE.findall(html)
        return [NUMBER.split(part) for part in [FIGURE.sub("<svg/>", html), *figures]]

    ours, theirs = pieces(text), pieces(gold)
    if len(ours) != len(theirs):
        return [f"{len(ours) - 1} figures instead of {len(theirs) - 1}"]
    found = []
    for index, (a, b) in enumerate(zip(ours, theirs)):
        where = f"figure {index}" if index else "text"
        if a[::2] != b[::2]:
            x, y = next(((x, y) for x, y in zip(a[::2], b[::2]) if x != y),
                        (f"{len(a) // 2} numbers", f"{len(b) // 2}"))
            found.append(f"{where}: {x[-200:]!r} instead of {y[-200:]!r}")
            continue
        for x, y in zip(a[1::2], b[1::2]):
            allowed = FIGURE_TOLERANCE if index else max(last_digit(x), last_digit(y))
            if x != y and not abs(float(x) - float(y)) <= allowed * (1 + 1e-9):
                found.append(f"{where}: {x} instead of {y}")
    return found


def test_case_report_matches_the_gold_file(tmp_path, monkeypatch):
    text = TIMESTAMP.sub("<!-- timestamp -->", render(tmp_path, monkeypatch, "one-dof"))
    text = ENVIRONMENT.sub("<!-- environment -->", text)
    assert REVISION.search(text)
    text = REVISION.sub("<!-- revision -->", text)
    assert SOLVER_COUNT.search(text)
    text = SOLVER_COUNT.sub("<!-- solver count --> right-hand-side evaluations", text)
    assert TIMESTAMP.search(render(tmp_path, monkeypatch, "one-dof", name="again.html"))
    if os.environ.get("FTS_UPDATE_GOLD"):
        GOLD.write_text(text, encoding="utf-8")
    differences = report_differences(text, GOLD.read_text(encoding="utf-8"))
    assert not differences, f"rerun with FTS_UPDATE_GOLD=1 if intended: {differences[:10]}"


def test_two_renders_differ_only_in_the_timestamp(tmp_path, monkeypatch):
    first = render(tmp_path, monkeypatch, "one-dof")
    second = render(tmp_path, monkeypatch, "one-dof")
    assert TIMESTAMP.sub("", first) == TIMESTAMP.sub("", second)
    assert len(TIMESTAMP.findall(first)) == 1


def test_failing_check_is_shown_at_the_top_in_words_and_colour(tmp_path, monkeypatch):
    text = render(tmp_path, monkeypatch, "one-dof", "--set", "impedance.inertia=0.5", code=1)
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


@NEEDS_CHROMIUM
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
    figures = [d for d in tree.iter(f"{{{NS['h']}}}figure")
               if d.get("id", "").startswith("sweep-")]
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


def test_paper_report_summary_names_every_design_with_its_verdict(paper_html):
    tree = parse_strict(paper_html.read_text(encoding="utf-8"))
    table = next(t for t in tree.iter(f"{{{NS['h']}}}table") if t.get("class") == "summary")
    rows = table.findall(".//h:tbody/h:tr", NS)
    sections = {s.get("id"): s for s in tree.findall(".//h:section", NS)
                if s.get("class") == "design"}
    assert len(rows) == len(sections) == 5
    for row in rows:
        cells = row.findall("h:td", NS)
        target = cells[0].find("h:a", NS).get("href")[1:]
        assert target in sections
        verdict = "".join(cells[1].itertext())
        section_verdict = "".join(next(d for d in sections[target].iter(f"{{{NS['h']}}}div")
                                       if "verdict" in (d.get("class") or "")).itertext())
        # the paper's designs are continuous: every one passes, judged continuous only (warn)
        assert section_verdict.startswith(verdict) and verdict == "WARN"
        assert "warning sampling" in section_verdict
        assert "1/s" in "".join(cells[3].itertext()) and "%" in "".join(cells[4].itertext())


CLAIMS = ("K_d P/(K_d + P)", "(18) the loop reaches K_d", "Fig. 6", "removes the steady-state",
          "shrink the y and φ transients")


def test_paper_report_claims_table_measures_each_claim(paper_html):
    tree = parse_strict(paper_html.read_text(encoding="utf-8"))
    table = next(t for t in tree.iter(f"{{{NS['h']}}}table") if t.get("class") == "claims")
    rows = [["".join(c.itertext()) for c in row.findall("h:td", NS)]
            for row in table.findall(".//h:tbody/h:tr", NS)]
    assert len(rows) >= 5
    text = " | ".join(" ".join(r) for r in rows)
    for claim in CLAIMS:
        assert claim in text, claim
    for number, claim, where, expected, measured, verdict in rows:
        assert re.search(r"\d", measured) and where and verdict == "pass", claim
    figures = [d for d in tree.iter(f"{{{NS['h']}}}h3")
               if (d.get("id") or "").startswith("overlay-")]
    assert [f.get("id") for f in figures] == ["overlay-24-28", "overlay-L-H"]


def test_claims_fail_when_the_measurements_contradict_them(paper_html):
    from fts_analysis.report.paper import section_five_claims

    fig6 = {"desired_static": [0.01, 0.0, 0.0], "equilibrium": {"x": [0.0100243, 6e-5, 3e-5]},
            "final_offset": [0.0100243, 6e-5, 2.6e-5], "final_error": [2.4e-5, 6e-5, 2.6e-5],
            "peak_error": [2.7e-5, 6.2e-5, 7.3e-5], "effective_stiffness": [[99.77]],
            "desired_stiffness": [[100.0]]}
    # (28) measured as if it were (24): no error removed, no stiffness reached; H as L
    rows = {r["claim"]: r["passed"] for r in section_five_claims(fig6, fig6, fig6)}
    verdicts = {key: [v for claim, v in rows.items() if key in claim]
                for key in ("leaves a steady-state", "removes", "shrink")}
    assert verdicts == {"leaves a steady-state": [True], "removes": [False], "shrink": [False]}


def test_the_report_records_what_produced_it(tmp_path, monkeypatch):
    import tomllib
    from importlib import metadata

    from fts_analysis.case.document import load_case

    text = render(tmp_path, monkeypatch, "arm6")
    assert str(Path(__file__).parents[2]) not in text  # no absolute paths of this checkout
    tree = parse_strict(text)
    table = next(t for t in tree.iter(f"{{{NS['h']}}}table") if t.get("class") == "environment")
    versions = dict(tuple("".join(c.itertext()) for c in row.findall("h:td", NS))
                    for row in table.findall(".//h:tbody/h:tr", NS))
    for name in ("numpy", "scipy", "control", "pin"):
        assert versions[name] == metadata.version(name)
    assert versions["python"].startswith(".".join(map(str, __import__("sys").version_info[:2])))
    assert "platform" in versions and "fts-analyze" in versions
    pre = next(p for p in tree.iter(f"{{{NS['h']}}}pre") if p.get("class") == "case")
    resolved = tomllib.loads("".join(pre.itertext()))
    assert resolved["robot"]["urdf"] == "arm6.urdf"
    assert resolved["impedance"] == load_case("arm6").document["impedance"] or \
        resolved["impedance"]["stiffness"] == [500.0, 500.0, 500.0, 50.0, 50.0, 50.0]
    assert "fts-analyze report arm6 -o report.html" in text


def test_report_progress_goes_to_a_terminal_only(capsys):
    from fts_analyze.cli import _ReportProgress

    quiet, loud = _ReportProgress(False), _ReportProgress(True)
    quiet(1, 5, "Fig. 6")
    assert capsys.readouterr().err == ""
    loud(2, 5, "Fig. 6: admittance (24)")
    loud.finish()
    assert "2/5 ready: Fig. 6: admittance (24)" in capsys.readouterr().err


def test_paper_report_figures_are_numbered_captioned_and_described(paper_html):
    """Every figure: a <figure> whose <figcaption> opens 'Figure N.' (N = 1, 2, ... in page
    order) and whose inline <svg> carries the same text as its aria-label (role img)."""
    tree = parse_strict(paper_html.read_text(encoding="utf-8"))
    figures = list(tree.iter(f"{{{NS['h']}}}figure"))
    assert len(figures) >= 10
    for number, figure in enumerate(figures, start=1):
        caption = figure.find("h:figcaption", NS)
        words = "".join(caption.itertext())
        assert words.startswith(f"Figure {number}. ") and "Supports" in words
        svg = figure.find("svg:svg", NS)
        assert svg.get("role") == "img"
        assert svg.get("aria-label") == words.removeprefix(f"Figure {number}. ")


def test_paper_report_names_the_commit_and_shows_warned_designs_in_amber(paper_html):
    text = paper_html.read_text(encoding="utf-8")
    revision = re.search(r"<td>fts-analyze source</td><td>([^<]*)</td>", text).group(1)
    assert re.fullmatch(r"git commit [0-9a-f]{40}, (un)?modified.*", revision) or \
        revision.startswith("installed package fts-analyze ")
    assert 'class="verdict warn"' in text and '<td class="warn">WARN</td>' in text
    assert text.count("SHA-256 of the resolved case") == 5
