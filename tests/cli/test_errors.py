"""The command group's one rule: exit 2 and one error line; --debug for the traceback."""

import json

import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

runner = CliRunner()


def _error_lines(result) -> list[str]:
    return [line for line in result.output.splitlines() if line.startswith("error:")]


@pytest.mark.parametrize(("args", "says"), [
    (["frobnicate"], "No such command 'frobnicate'; commands: analyze"),
    (["analyze", "one-dof", "--frobnicate"], "No such option: --frobnicate; options of"),
    (["sweep", "one-dof"], "Missing option '--grid'; expected --grid: Axis section.key="),
    (["sweep", "one-dof", "--grid", "impedance.inertia=2:5:3", "--jobs", "x"],
     "Invalid value for '--jobs'"),
])
def test_usage_errors_are_one_line(args, says):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert len(_error_lines(result)) == 1 and says in _error_lines(result)[0]
    assert "╭" not in result.output and "Usage:" not in result.output


def test_debug_adds_the_traceback_anywhere_on_the_line():
    quiet = runner.invoke(app, ["analyze", "one-dof", "--set", "robot.mass=-1"])
    loud = runner.invoke(app, ["analyze", "one-dof", "--debug", "--set", "robot.mass=-1"])
    first = runner.invoke(app, ["--debug", "analyze", "one-dof", "--set", "robot.mass=-1"])
    assert quiet.exit_code == loud.exit_code == first.exit_code == 2
    assert "Traceback" not in quiet.output
    assert "Traceback" in loud.output and "Traceback" in first.output
    assert _error_lines(loud) == _error_lines(quiet) == ["error: case key 'robot.mass' = -1: "
                                                         "must be > 0"]


def test_an_unexpected_error_is_one_line_too(monkeypatch):
    import fts_analysis

    def broken(case, *args, **kwargs):
        raise RuntimeError("something nobody planned for")

    monkeypatch.setattr(fts_analysis, "analyze", broken)  # the command calls fts_analysis.analyze
    result = runner.invoke(app, ["analyze", "one-dof", "--json"])
    assert result.exit_code == 2
    assert _error_lines(result) == ["error: unexpected RuntimeError: something nobody planned "
                                    "for (a bug, or an input the checks missed; --debug shows "
                                    "the traceback)"]
    assert json.loads(result.stdout.splitlines()[0])["key"] is None


def test_json_error_object_names_the_key():
    result = runner.invoke(app, ["check", "one-dof", "--json", "--set", "load.step_time=9"])
    assert result.exit_code == 2
    error = json.loads(result.stdout)
    assert error["key"] == "load.step_time"
    assert error["error"].startswith("case key 'load.step_time' = 9 s: expected less than")


def test_a_message_is_cut_not_echoed_whole():
    result = runner.invoke(app, ["analyze", "one-dof", "--set", "name=" + "x" * 10_000,
                                 "--set", "robot.mass=abc" + "y" * 10_000])
    assert result.exit_code == 2
    assert len(_error_lines(result)) == 1 and len(_error_lines(result)[0]) < 700
