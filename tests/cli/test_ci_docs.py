"""The CI workflows of docs/guide/ci.md parse as YAML and run only commands and options that
exist (issue 27)."""

import re
import shlex
from pathlib import Path

import pytest
from fts_analyze.cli import app
from typer.main import get_command

yaml = pytest.importorskip("yaml")
CI = Path(__file__).parents[2] / "docs" / "guide" / "ci.md"


def _blocks():
    return re.findall(r"```yaml\n(.*?)```", CI.read_text(), re.S)


def _commands(node):
    if isinstance(node, dict):
        for key, value in node.items():
            if key in ("run", "script") or isinstance(value, (dict, list)):
                yield from _commands(value)
    elif isinstance(node, list):
        for item in node:
            yield from _commands(item)
    elif isinstance(node, str) and node.startswith("fts-analyze "):
        yield node


def test_every_workflow_parses_and_runs_real_commands():
    blocks = [yaml.safe_load(b) for b in _blocks()]
    assert len(blocks) >= 3  # the GitLab job of "In your CI", GitHub Actions, GitLab
    commands = get_command(app).commands
    used = set()
    for block in blocks:
        for line in _commands(block):
            words = shlex.split(line.split(">")[0])
            name = words[1]
            assert name in commands, line
            options = {w for w in words[2:] if w.startswith("-")}
            known = {o for p in commands[name].params for o in p.opts}
            assert options <= known, (line, options - known)
            used.add(name)
    assert {"check", "compare", "report"} <= used
    github = next(b for b in blocks if "jobs" in b)
    assert any("upload-artifact" in str(s.get("uses", "")) for s in github["jobs"]["design"]
               ["steps"])
    gitlab = next(b for b in blocks if "design-check" in b and "artifacts" in b["design-check"]
                  and "reports" in b["design-check"]["artifacts"])
    assert gitlab["design-check"]["artifacts"]["reports"]["junit"] == "reports/checks.xml"
