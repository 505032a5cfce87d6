"""inspect URDF [--json] (issue 27): against the file's own XML and a closed-form weight."""

import json
from pathlib import Path

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

pytest.importorskip("pinocchio")
runner = CliRunner()
ARM6 = Path(__file__).parents[2] / "fts_analysis" / "case" / "presets" / "arm6.urdf"


def test_inspect_json_of_arm6_lists_limits_and_tool0():
    run = runner.invoke(app, ["inspect", str(ARM6), "--json"])
    assert run.exit_code == 0, run.output
    info = json.loads(run.stdout)
    joints = {j["name"]: j for j in info["joints"]}
    assert (joints["shoulder_pan_joint"]["lower"], joints["shoulder_pan_joint"]["upper"]) == (
        -6.2832, 6.2832)
    assert (joints["elbow_joint"]["lower"], joints["elbow_joint"]["upper"]) == (-3.1416, 3.1416)
    assert "tool0" in info["frames"] and info["end_effector_candidate"] == "tool0"
    # closed form at rest: the force is the total weight, the moment r_com x (m g)
    mass = info["total_mass"]
    wrench = info["base_wrench_at_rest"]
    assert np.allclose(wrench["force"], [0.0, 0.0, -9.81 * mass], rtol=1e-12, atol=1e-9)
    assert abs(wrench["moment"][2]) < 1e-9


def test_inspect_text_and_a_missing_file():
    run = runner.invoke(app, ["inspect", str(ARM6)])
    assert run.exit_code == 0 and "end-effector candidate: tool0" in run.stdout
    assert runner.invoke(app, ["inspect", "no/such.urdf"]).exit_code == 2
