"""JUnit XML of a verdict, the report format CI servers read (GitHub Actions, GitLab, Jenkins).

One <testsuite> per case, one <testcase> per check (named by the check), a <failure> for a
check that failed (its detail and values), and the result's warnings (issue 23: a list of
{name, detail, values}, where the result has them) as the suite's <system-out>. Written with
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
