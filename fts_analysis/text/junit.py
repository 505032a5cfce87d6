"""JUnit XML of a verdict, the report format CI servers read (GitHub Actions, GitLab, Jenkins).

One <testsuite> per case (``sweep_junit_xml``: per grid), one <testcase> per check (named by
the check), a <failure> for a check that failed (its detail and values), and the result's
warnings (issue 23: a list of {name, detail, values}, where the result has them) as the
suite's <system-out>. Written with
the standard library; tests validate it against a JUnit XSD.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ElementTree

SUITE_CLASS = "fts-analyze"


def _warnings(result) -> list:
    return list(getattr(result, "warnings", None) or [])


def _warning_line(warning) -> str:
    get = warning.get if isinstance(warning, dict) else lambda k, d=None: getattr(warning, k, d)
    return f"warning {get('name', '?')}: {get('detail', '')}"


def junit_xml(results: list[tuple[str, object]]) -> bytes:
    """The JUnit XML document (UTF-8 bytes) of [(case name, AnalysisResult), ...]."""
    suites = ElementTree.Element("testsuites", name=SUITE_CLASS)
    total = failures = 0
    for name, result in results:
        checks = list(result.checks)
        failed = [c for c in checks if not c.passed]
        suite = ElementTree.SubElement(suites, "testsuite", name=name, tests=str(len(checks)),
                                       failures=str(len(failed)), errors="0", skipped="0",
                                       time="0")
        for check in checks:
            case = ElementTree.SubElement(suite, "testcase", name=check.name,
                                          classname=f"{SUITE_CLASS}.{name}", time="0")
            if not check.passed:
                failure = ElementTree.SubElement(case, "failure", message=check.detail,
                                                 type="check")
                failure.text = f"{check.detail}\nvalues: {json.dumps(check.values)}"
        lines = [_warning_line(w) for w in _warnings(result)]
        if lines:
            ElementTree.SubElement(suite, "system-out").text = "\n".join(lines)
        total, failures = total + len(checks), failures + len(failed)
    suites.set("tests", str(total))
    suites.set("failures", str(failures))
    return ElementTree.tostring(suites, encoding="utf-8", xml_declaration=True)


def sweep_junit_xml(summary, name: str) -> bytes:
    """The JUnit XML document (UTF-8 bytes) of a sweep (a SweepSummary): one <testsuite>
    for the grid, one <testcase> per check, which passes only when the check passes at every
    grid point (the design holds over the whole grid, as a robustness gate); a <failure> says
    at how many of the points it fails. The suite's <system-out> names the grid, the points
    that pass every check, and the failing point nearest to the design where it is known."""
    suites = ElementTree.Element("testsuites", name=SUITE_CLASS)
    counts = dict(summary.check_counts)
    failed = [c for c in summary.check_names if counts.get(c, 0) < summary.points]
    suite = ElementTree.SubElement(suites, "testsuite", name=f"{name} (sweep)",
                                   tests=str(len(summary.check_names)),
                                   failures=str(len(failed)), errors="0", skipped="0",
                                   time=f"{summary.compute_seconds:.3f}")
    for check in summary.check_names:
        case = ElementTree.SubElement(suite, "testcase", name=check,
                                      classname=f"{SUITE_CLASS}.{name}.sweep", time="0")
        if check in failed:
            bad = summary.points - counts.get(check, 0)
            text = f"{check} fails at {bad} of {summary.points} grid points"
            failure = ElementTree.SubElement(case, "failure", message=text, type="sweep")
            values = {"failing_points": bad, "points": summary.points}
            failure.text = f"{text}\nvalues: {json.dumps(values)}"
    grid = " x ".join(f"{a.label}={float(a.values[0]):g}:{float(a.values[-1]):g}:"
                      f"{a.values.size}{' (log)' if a.log else ''}" for a in summary.axes)
    lines = [f"grid {grid}: {summary.points} points, {summary.passing_points} pass every "
             f"check, {summary.stable_points} stable"]
    if summary.nearest is not None:
        where = ", ".join(f"{a.label}={float(v):.6g}" for a, v in
                          zip(summary.axes, summary.nearest[1]))
        lines.append(f"the failing point nearest to the design: {where}")
    ElementTree.SubElement(suite, "system-out").text = "\n".join(lines)
    suites.set("tests", str(len(summary.check_names)))
    suites.set("failures", str(len(failed)))
    return ElementTree.tostring(suites, encoding="utf-8", xml_declaration=True)
