"""fts-analyze tune: its JSON, the tuned case file that check gives the same verdict, exit
codes 0 / 1 / 2, and -o that never overwrites without --force."""

import json
import tomllib

import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

runner = CliRunner()
ONE_DOF = ["tune", "one-dof", "--set", "requirements.max_stiffness_error=0.1",
           "--free", "impedance.stiffness=10:2000", "--log", "impedance.stiffness",
           "--free", "impedance.inertia=0.5:10", "--maximize", "stiffness_error",
           "--seed", "3", "--budget", "120", "--quiet"]


def test_tune_writes_a_case_that_check_passes_with_the_same_objective(tmp_path):
    tuned = tmp_path / "tuned.toml"
    out = runner.invoke(app, [*ONE_DOF, "-o", str(tuned), "--json"])
    assert out.exit_code == 0, out.output
    found = json.loads(out.stdout)
    for key in ("found", "objective", "best", "evaluations", "seconds", "verdict", "binding",
                "checks"):
        assert key in found
    assert found["found"] and found["evaluations"] <= 120
    assert set(found["best"]) == {"impedance.stiffness", "impedance.inertia"}
    written = tomllib.loads(tuned.read_text())
    assert written["impedance"]["stiffness"] == found["best"]["impedance.stiffness"]
    assert written["sources"]["impedance.stiffness"].startswith("tune: impedance.stiffness = ")
    assert "maximize stiffness_error, seed 3" in written["sources"]["impedance.inertia"]
    assert written["requirements"]["max_stiffness_error"] == 0.1  # --set values are kept
    check = runner.invoke(app, ["check", str(tuned), "--json"])
    assert check.exit_code == 0, check.output
    checked = json.loads(check.stdout)
    assert checked["verdict"] == found["verdict"]
    error = next(c for c in checked["checks"] if c["name"] == "stiffness_error")
    assert error["values"]["error"] == pytest.approx(found["objective"], rel=1e-12)
    again = runner.invoke(app, [*ONE_DOF, "-o", str(tuned)])
    assert again.exit_code == 2 and "--force" in again.output
    forced = runner.invoke(app, [*ONE_DOF, "-o", str(tuned), "--force"])
    assert forced.exit_code == 0, forced.output
    assert "binding" in forced.stdout and "before" in forced.stdout


def test_tune_exits_1_when_nothing_passes_and_names_what_is_violated():
    out = runner.invoke(app, ["tune", "one-dof", "--free", "impedance.inertia=0.2:0.9",
                              "--budget", "20", "--quiet"])
    assert out.exit_code == 1, out.output
    assert "found: none" in out.stdout and "inertia_condition" in out.stdout


@pytest.mark.parametrize("arguments, words", [
    (["--free", "robot.wings=1:2"], ["unknown numeric key 'robot.wings'"]),
    (["--free", "impedance.inertia=3:2"], ["LO = 3 >= HI = 2"]),
    (["--free", "impedance.inertia=2:9", "--strict"], ["--strict", "continuous"]),
    (["--free", "impedance.inertia=2:9", "--budget", "0"], ["--budget = 0"]),
])
def test_tune_refuses_bad_input_with_one_line_and_a_json_error(arguments, words):
    out = runner.invoke(app, ["tune", "one-dof", *arguments, "--json"])
    assert out.exit_code == 2
    error = json.loads(out.stdout)
    assert set(error) >= {"error", "key"}
    for word in words:
        assert word in error["error"]
