"""fts-analyze init: a starting case that loads and analyses, on arm6, panda and an arm the
other tests do not use (xarm7 of example-robot-data); its numbers against the URDF's own
limits (ElementTree), the closed form D_d = 2 zeta sqrt(M_d K_d) per axis, and a [sources]
entry for every value written."""

import math
import re
import tomllib
from importlib import resources
from xml.etree import ElementTree

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.case.document import load_case
from fts_analysis.models.urdf_source import example_robot_data_share, resolve_uri

runner = CliRunner()
ARM6 = str(resources.files("fts_analysis.case.presets").joinpath("arm6.urdf"))
ERD = "package://example-robot-data/robots/"
ROBOTS = [ARM6, ERD + "panda_description/urdf/panda.urdf",
          ERD + "xarm_description/urdf/xarm7.urdf"]
needs_erd = pytest.mark.skipif(example_robot_data_share() is None,
                               reason="example-robot-data is not installed")


def _limits(urdf: str) -> dict:
    root = ElementTree.parse(resolve_uri(urdf)).getroot()
    return {j.get("name"): (float(j.find("limit").get("lower")),
                            float(j.find("limit").get("upper")))
            for j in root.findall("joint") if j.get("type") in ("revolute", "prismatic")}


def _init(tmp_path, urdf, *options):
    path = tmp_path / "case.toml"
    run = runner.invoke(app, ["init", urdf, "-o", str(path), *options])
    assert run.exit_code == 0, run.output
    return path, run


@pytest.mark.parametrize("urdf", [ROBOTS[0], pytest.param(ROBOTS[1], marks=needs_erd),
                                  pytest.param(ROBOTS[2], marks=needs_erd)])
def test_init_then_check_does_not_exit_2(tmp_path, urdf):
    path, run = _init(tmp_path, urdf)
    assert "init: end effector:" in run.stderr
    check = runner.invoke(app, ["check", str(path)])
    assert check.exit_code in (0, 1), check.output
    doc = tomllib.loads(path.read_text())
    case = load_case(str(path))
    # q0 inside the middle 70 % of every limited chain joint's range (the URDF text's limits)
    limits, chain = _limits(urdf), case_chain(doc, urdf)
    for name, value in zip(chain, doc["robot"]["q0"]):
        if name in limits and limits[name][1] - limits[name][0] < 2 * math.pi * 1.5:
            lower, upper = limits[name]
            assert lower + 0.15 * (upper - lower) - 1e-4 <= value
            assert value <= upper - 0.15 * (upper - lower) + 1e-4
    # D_d from damping_ratio 1: 2 sqrt(M_d K_d) per axis (diagonal targets)
    m_d, k_d = np.array(doc["impedance"]["inertia"]), np.array(doc["impedance"]["stiffness"])
    np.testing.assert_allclose(case.impedance.damping, np.diag(2 * np.sqrt(m_d * k_d)),
                               rtol=1e-12, atol=1e-12)
    keys = {f"{s}.{k}" for s, sec in doc.items() if isinstance(sec, dict) and s != "sources"
            for k in sec}
    assert keys <= set(doc["sources"]), keys - set(doc["sources"])


def case_chain(doc: dict, urdf: str) -> list:
    """Moving joints from the root to the end effector, from the URDF text."""
    root = ElementTree.parse(resolve_uri(urdf)).getroot()
    parent = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain, link = [], doc["robot"]["end_effector"]
    while link in parent:
        joint = parent[link]
        if joint.get("type") != "fixed" and joint.find("mimic") is None:
            chain.append(joint.get("name"))
        link = joint.find("parent").get("link")
    return chain[::-1]


@needs_erd
def test_panda_fingers_are_locked_inside_their_limits_and_said_so(tmp_path):
    path, run = _init(tmp_path, ROBOTS[1])
    locked = tomllib.loads(path.read_text())["robot"]["locked_joints"]
    limits = _limits(ROBOTS[1])
    assert set(locked) == {"panda_finger_joint1", "panda_finger_joint2"}
    assert all(limits[k][0] <= v <= limits[k][1] for k, v in locked.items())
    assert "locked off the chain" in run.stderr


def test_sample_time_and_options_are_written(tmp_path):
    q0 = "[0.0, -1.2, 1.5, -1.87, -1.5708, 0.0]"
    path, _ = _init(tmp_path, ARM6, "--sample-time", "0.001", "--end-effector", "tool0",
                    "--q0", q0)
    doc = tomllib.loads(path.read_text())
    assert doc["implementation"]["sample_time"] == 0.001
    assert doc["robot"]["q0"] == [0.0, -1.2, 1.5, -1.87, -1.5708, 0.0]
    assert doc["sources"]["robot.q0"] == "given to init (--q0)"
    assert (tmp_path / doc["robot"]["urdf"]).resolve() == resolve_uri(ARM6).resolve()


@pytest.mark.parametrize("options, message", [
    (["--q0", "[0.0, 1.0]"], r"^error: --q0 has 2 entries; expected 6"),
    (["--task", "cylindrical"], r"^error: --task 'cylindrical': expected one of spatial"),
    (["--end-effector", "nowhere"], r"^error: --end-effector 'nowhere': not a link"),
    (["--sample-time", "-1"], r"^error: --sample-time = -1: expected a period"),
])
def test_bad_options_exit_2_with_one_line(tmp_path, options, message):
    run = runner.invoke(app, ["init", ARM6, "-o", str(tmp_path / "c.toml"), *options])
    assert run.exit_code == 2
    assert len(run.output.strip().splitlines()) == 1
    assert re.match(message, run.output.strip())
    assert not (tmp_path / "c.toml").exists()


def test_output_is_never_overwritten_without_force(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text("kept\n")
    run = runner.invoke(app, ["init", ARM6, "-o", str(path)])
    assert run.exit_code == 2 and "--force" in run.output
    assert path.read_text() == "kept\n"
    assert runner.invoke(app, ["init", ARM6, "-o", str(path), "--force"]).exit_code == 0
    assert path.read_text().count("[sources]") == 1


def test_a_relative_urdf_is_written_relative_to_the_case_file(tmp_path, monkeypatch):
    monkeypatch.chdir(resolve_uri(ARM6).parent)
    out = tmp_path / "deeper" / "case.toml"
    out.parent.mkdir()
    assert runner.invoke(app, ["init", "arm6.urdf", "-o", str(out)]).exit_code == 0
    written = tomllib.loads(out.read_text())["robot"]["urdf"]
    assert (out.parent / written).resolve() == resolve_uri(ARM6).resolve()
    assert runner.invoke(app, ["check", str(out)]).exit_code in (0, 1)
