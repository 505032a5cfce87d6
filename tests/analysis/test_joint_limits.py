"""The distance of the loaded equilibrium to the joint limits, against the limits read from
the URDF text itself (ElementTree, not Pinocchio), and the ``joint_limits`` warning."""

import json
from importlib import resources
from xml.etree import ElementTree

import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import load_case

runner = CliRunner()
JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
          "wrist_2_joint", "wrist_3_joint")


def _urdf_limits() -> dict:
    text = resources.files("fts_analysis.case.presets").joinpath("arm6.urdf").read_text()
    return {j.get("name"): (float(j.find("limit").get("lower")),
                            float(j.find("limit").get("upper")))
            for j in ElementTree.fromstring(text).iter("joint") if j.find("limit") is not None}


def _expected(q) -> tuple[str, float, float]:
    """(joint, distance, share) of the nearest limit by share of the range, from the URDF."""
    limits = _urdf_limits()
    rows = []
    for name, value in zip(JOINTS, q):
        lower, upper = limits[name]
        distance = min(value - lower, upper - value)
        rows.append((distance / (upper - lower), name, distance))
    share, name, distance = min(rows)
    return name, distance, share


def test_arm6_reports_the_nearest_limit_at_the_loaded_equilibrium():
    result = analyze(load_case("arm6"))
    limits = result.extra["joint_limits"]
    name, distance, share = _expected(result.equilibrium["q"])
    assert limits["joint"] == name == "elbow_joint"
    assert limits["distance"] == pytest.approx(distance, abs=1e-12)
    assert limits["share"] == pytest.approx(share, abs=1e-12)
    assert limits["side"] == "upper" and limits["limit"] == pytest.approx(3.1416, abs=1e-12)
    assert limits["within_margin"] == []
    assert "joint_limits" not in [w.name for w in result.warnings]
    # the load moves the arm: the distance is the equilibrium's, not q0's
    q0_distance = 3.1416 - 1.5
    assert abs(limits["distance"] - q0_distance) > 1e-4


def test_a_joint_inside_the_margin_warns_and_check_strict_fails(tmp_path):
    # shoulder_pan 0.2 rad from +6.2832: 1.6 % of its 12.57 rad range, inside 5 %
    q0 = "robot.q0=[6.0832, -1.2, 1.5, -1.87, -1.5708, 0.0]"
    result = analyze(load_case("arm6", [q0]))
    limits = result.extra["joint_limits"]
    name, distance, share = _expected(result.equilibrium["q"])
    assert limits["joint"] == name == "shoulder_pan_joint"
    assert limits["distance"] == pytest.approx(distance, abs=1e-12)
    assert share < 0.05
    assert limits["within_margin"] == ["shoulder_pan_joint"]
    warning = next(w for w in result.warnings if w.name == "joint_limits")
    assert warning.detail.startswith("near a joint limit: under the load 'shoulder_pan_joint'")
    assert warning.values["share"] == pytest.approx(share, abs=1e-12)
    assert runner.invoke(app, ["check", "arm6", "--set", q0]).exit_code == 0  # warn
    assert runner.invoke(app, ["check", "arm6", "--set", q0, "--strict"]).exit_code == 1
    out = runner.invoke(app, ["analyze", "arm6", "--set", q0, "--json"])
    data = json.loads(out.output)
    assert data["joint_limits"]["joint"] == "shoulder_pan_joint"
    assert "joint_limits" in [w["name"] for w in data["warnings"]]


@pytest.mark.parametrize("margin, warns", [(0.3, True), (0.2, False)])
def test_the_margin_is_a_share_of_the_range(margin, warns):
    # arm6's elbow settles 26.6 % of its range from the upper limit
    result = analyze(load_case("arm6", [f"requirements.joint_limit_margin={margin}"]))
    assert result.extra["joint_limits"]["share"] == pytest.approx(0.2664, abs=1e-3)
    assert ("joint_limits" in [w.name for w in result.warnings]) == warns


def test_planar_cases_have_no_joint_limits():
    assert "joint_limits" not in (analyze(load_case("paper-L")).extra or {})


def test_a_bad_margin_exits_2():
    out = runner.invoke(app, ["check", "arm6", "--set", "requirements.joint_limit_margin=2"])
    assert out.exit_code == 2
    assert "requirements.joint_limit_margin" in out.output
    assert len(out.output.strip().splitlines()) == 1
