"""HTML stability reports: plain data first, then a template context, then Jinja2 rendering.

A report is a list of sections, one per case; the paper report chains the 1-DOF analysis and
the three Cartesian runs of Figs. 6-8. Figures are inline SVG, so the file is self-contained.
"""

from __future__ import annotations

import functools
import re

from fts_analysis.case.sections import Case
from fts_analysis.report import paper
from fts_analysis.report.panels import ReportSection
from fts_analysis.report.parts import SectionSpec, serial_section
from fts_analysis.report.provenance import environment_rows
from fts_analysis.report.summary import table_of_contents


def case_section(case: Case, title: str | None = None, anchor: str = "section-1",
                 source: str | None = None) -> ReportSection:
    """Analyse and simulate a case and gather everything its report section shows.

    ``source`` is the case file or preset the case came from (its folder anchors the relative
    paths of the resolved case shown in the report).
    """
    return serial_section(SectionSpec(case, title, anchor, source))


def paper_sections(jobs: int = 0, progress=None) -> list[ReportSection]:
    """The paper reproduction: Section III, then Figs. 6-8 (see paper_report.paper_sections)."""
    return paper.paper_sections(jobs, progress)


CONTROL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]")


def printable(text: str) -> str:
    """``text`` with every control character but tab and newlines written as its escape
    (NUL as \\x00, ESC as \\x1b): HTML and XML allow none of them raw, and a terminal escape
    in a case name must not reach a browser or a log as one."""
    return CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


@functools.lru_cache(maxsize=None)
def _template():
    import jinja2  # Jinja2: only when a report is rendered

    def finalize(value):  # every value the template prints, escaped or marked safe
        if isinstance(value, jinja2.utils.markupsafe.Markup):
            return jinja2.utils.markupsafe.Markup(printable(str(value)))
        return printable(value) if isinstance(value, str) else value

    env = jinja2.Environment(loader=jinja2.PackageLoader("fts_analyze", "templates"),
                             autoescape=True, undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, finalize=finalize)
    env.filters["alt"] = lambda svg, text: jinja2.utils.markupsafe.Markup(
        with_alternative_text(str(svg), str(jinja2.utils.markupsafe.escape(text))))
    return env.get_template("report.html.j2")


SVG_START = re.compile(r"<svg\b")
FIGCAPTION = re.compile(r"<figcaption>")


def with_alternative_text(svg: str, escaped: str) -> str:
    """The inline ``<svg>`` announced as one image with ``escaped`` (HTML-escaped text) as its
    accessible name: role="img" and aria-label on the element itself."""
    return SVG_START.sub(f'<svg role="img" aria-label="{escaped}"', svg, count=1)


def numbered_figures(html: str) -> str:
    """Every ``<figcaption>`` opened with 'Figure N.', N counting the figures in page order."""
    count = iter(range(1, 1 << 30))
    return FIGCAPTION.sub(lambda _: f'<figcaption><b class="figure-number">Figure {next(count)}.'
                                    '</b> ', html)


@functools.lru_cache(maxsize=None)
def _environment(version: str) -> tuple:
    return tuple(environment_rows(version))


def prepare_rendering(version: str) -> None:
    """Load the template and the versions now (about 0.1 s), e.g. while a pool computes."""
    _template()
    _environment(version)


def render_report(title: str, sections: list[ReportSection], command: str, version: str,
                  timestamp: str, claims: dict | None = None) -> str:
    """The HTML text of a report (templates/report.html.j2, autoescaped)."""
    failed = [s for s in sections if not s.passed]
    warned = [s for s in sections if s.passed and s.warnings]
    environment = list(_environment(version))
    revision = next(r["version"] for r in environment if r["name"] == "fts-analyze source")
    return numbered_figures(_template().render(
        title=title, sections=sections, failed=failed, warned=warned, command=command,
        version=version, revision=revision,
        timestamp=timestamp, claims=claims, environment=environment,
        contents=table_of_contents(sections, claims)))
