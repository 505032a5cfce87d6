"""The command line: outputs, exit codes and one-line errors."""

import json
import subprocess
import sys

import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

runner = CliRunner()


def run(*args):
    return runner.invoke(app, list(args))


def test_analyze_json_has_the_contract_keys():
    result = run("analyze", "one-dof", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    for key in ("kind", "variant", "stable", "eigenvalues", "equilibrium",
                "effective_stiffness", "checks"):
        assert key in data
    assert data["kind"] == "one-dof" and data["variant"] == "basic" and data["stable"] is True
    assert len(data["eigenvalues"]) == 4 and all(len(e) == 2 for e in data["eigenvalues"])
    assert data["equilibrium"]["x_d"] == pytest.approx(0.01, rel=1e-12)  # F/K_d
    assert data["equilibrium"]["x"] == pytest.approx(0.01 + 1 / 5000, rel=1e-12)  # (17)
    assert data["effective_stiffness"] == pytest.approx(100 * 5000 / 5100, rel=1e-12)
    assert all({"name", "passed", "detail"} <= set(c) for c in data["checks"])


def test_analyze_text_output():
    result = run("analyze", "one-dof")
    assert result.exit_code == 0
    assert "verdict: WARN: all 10 checks passed" in result.stdout  # judged continuous only
    assert "  warning sampling: judged as an ideal continuous controller only" in result.stdout
    assert "[pass] inertia_condition" in result.stdout
    sampled = run("analyze", "one-dof", "--set", "implementation.sample_time=0.001")
    assert "verdict: PASS: stable, all" in sampled.stdout and "warning" not in sampled.stdout


@pytest.mark.parametrize(("overrides", "failed_check"), [
    (["--set", "impedance.inertia=0.5"], "inertia_condition"),
    (["--set", "impedance.inertia=1"], "inertia_condition"),
    (["--set", "admittance.variant=compensated", "--set", "impedance.stiffness=5000"],
     "stiffness_bound"),
    (["--set", "admittance.variant=compensated", "--set", "impedance.stiffness=7000"],
     "stiffness_bound"),
])
def test_check_exits_1_naming_the_failed_check(overrides, failed_check):
    result = run("check", "one-dof", *overrides, "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert failed_check in [c["name"] for c in data["checks"] if not c["passed"]]
    text = run("check", "one-dof", *overrides)
    assert text.exit_code == 1 and f"[FAIL] {failed_check}" in text.stdout


def test_check_passes_for_the_preset_and_compensated():
    assert run("check", "one-dof").exit_code == 0
    assert run("check", "one-dof", "--set", "admittance.variant=compensated").exit_code == 0


@pytest.mark.parametrize(("args", "message"), [
    (["--set", "robot.mass=-1"], "'robot.mass' = -1: must be > 0"),
    (["--set", "position_controller.p=0"], "'position_controller.p' = 0: must be > 0"),
    (["--set", "impedance.damping=nan"], "'impedance.damping' = nan: expected a finite number"),
    (["--set", "impedance.stiffness=inf"], "expected a finite number"),
    (["--set", "robot.mass=[1, 2]"], "'robot.mass' = [1, 2]: expected a number"),
    (["--set", "robot.wheels=4"], "unknown key 'robot.wheels'"),
    (["--set", "wheels.count=4"], "unknown section [wheels]"),
    (["--set", "robot.mass"], "--set 'robot.mass': expected section.key=value"),
])
@pytest.mark.parametrize("command", ["analyze", "check", "show"])
def test_bad_input_is_one_line_and_exit_2(command, args, message):
    result = run(command, "one-dof", *args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr


def test_missing_and_malformed_files_exit_2(tmp_path, write_case):
    result = run("analyze", str(tmp_path / "absent.toml"))
    assert result.exit_code == 2 and "no such file, and not a preset" in result.stderr
    result = run("analyze", write_case("kind = 'one-dof'\n[robot\nmass = 1"))
    assert result.exit_code == 2 and "not valid TOML" in result.stderr


def test_case_file_round_trips_through_show(write_case, one_dof_doc, tmp_path):
    shown = run("show", write_case(one_dof_doc), "--set", "robot.mass=2")
    assert shown.exit_code == 0
    again = tmp_path / "again.toml"
    again.write_text(shown.stdout)
    data = json.loads(run("analyze", str(again), "--json").stdout)
    direct = json.loads(run("analyze", "one-dof", "--set", "robot.mass=2", "--set",
                            "name=test mass", "--json").stdout)
    assert data["eigenvalues"] == direct["eigenvalues"]


def test_presets_lists_one_dof():
    result = run("presets")
    names = [line.split("\t")[0] for line in result.stdout.splitlines()]
    assert result.exit_code == 0 and ({"one-dof", "paper-L", "paper-H", "arm6", "paper"}
                                      <= set(names))


@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_bode_writes_a_figure(tmp_path, suffix):
    out = tmp_path / f"bode{suffix}"
    result = run("bode", "one-dof", "-o", str(out))
    assert result.exit_code == 0, result.output
    head = out.read_bytes()[:200]
    assert (b"<svg" in head or b"<?xml" in head) if suffix == ".svg" else head.startswith(
        b"\x89PNG")
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary left behind


def test_bode_rejects_other_formats_and_writes_nothing(tmp_path):
    out = tmp_path / "bode.pdf"
    result = run("bode", "one-dof", "-o", str(out))
    assert result.exit_code == 2 and "expected a file ending in .svg or .png" in result.stderr
    assert not out.exists()


def test_bode_on_bad_case_leaves_no_file(tmp_path):
    out = tmp_path / "bode.svg"
    result = run("bode", "one-dof", "-o", str(out), "--set", "robot.mass=0")
    assert result.exit_code == 2 and list(tmp_path.iterdir()) == []


def test_help_does_not_import_heavy_libraries():
    code = (
        "import sys\n"
        "sys.argv = ['fts-analyze', '--help']\n"
        "from fts_analyze.cli import main\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        "heavy = [m for m in ('control', 'sympy', 'matplotlib', 'scipy', 'pinocchio')"
        " if m in sys.modules]\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout, out.stdout


@pytest.mark.parametrize("command", ["analyze", "check", "compare", "bode", "simulate", "sweep",
                                     "report", "contacts", "inspect", "init"])
def test_help_of_every_command_that_gates_states_its_exit_codes(command):
    result = runner.invoke(app, [command, "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    assert "Exit codes: 0" in text and "2 bad input" in text
