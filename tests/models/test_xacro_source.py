"""xacro robots (issue 27): a property, a macro, an argument, an include through $(find) around
arm6 must check as arm6; expansion errors name the file and the line."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.errors import CaseError
from fts_analysis.models.xacro_source import expand_xacro

pytest.importorskip("xacro")
pytest.importorskip("pinocchio")
runner = CliRunner()
PRESETS = Path(__file__).parents[2] / "fts_analysis" / "case" / "presets"
LIMIT6 = '<limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>'


def arm6_xacro(folder: Path) -> Path:
    """arm6.urdf rewritten with a property (the elbow limit), a macro (the wrist limits), an
    argument with a default (the forearm length) and an include found through $(find)."""
    (folder / "urdf").mkdir(parents=True)
    (folder / "package.xml").write_text("<package><name>acme_arm6_description</name></package>")
    text = (PRESETS / "arm6.urdf").read_text()
    text = text.replace('<robot name="arm6">', '<robot name="arm6" '
                        'xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
                        '  <xacro:arg name="forearm" default="0.39225"/>\n'
                        '  <xacro:property name="elbow_limit" value="3.1416"/>\n'
                        '  <xacro:include filename="$(find acme_arm6_description)/urdf/'
                        'macros.xacro"/>')
    assert "xmlns:xacro" in text
    text = text.replace('lower="-3.1416" upper="3.1416"',
                        'lower="${-elbow_limit}" upper="${elbow_limit}"')
    text = text.replace('<origin xyz="0 0 0.39225"', '<origin xyz="0 0 $(arg forearm)"')
    text = text.replace(LIMIT6, "<xacro:wrist_limit/>")
    (folder / "urdf" / "macros.xacro").write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro">'
        f'<xacro:macro name="wrist_limit">{LIMIT6}</xacro:macro></robot>')
    path = folder / "urdf" / "arm6.urdf.xacro"
    path.write_text(text)
    return path


def _case(tmp_path: Path, urdf: str, extra: str = "") -> Path:
    text = (PRESETS / "arm6.toml").read_text().replace('"arm6.urdf"', f'"{urdf}"')
    text = text.replace('task = "spatial"', 'task = "spatial"\n' + extra)
    case = tmp_path / "case.toml"
    case.write_text(text)
    return case


def _analysis(args):
    result = runner.invoke(app, ["analyze", *args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_a_xacro_around_arm6_checks_like_arm6(tmp_path):
    path = arm6_xacro(tmp_path / "Acme")
    ours = _analysis([str(_case(tmp_path, str(path)))])
    preset = _analysis(["arm6"])
    assert ours["passed"] == preset["passed"]
    assert [c["passed"] for c in ours["checks"]] == [c["passed"] for c in preset["checks"]]
    assert np.allclose(ours["eigenvalues"], preset["eigenvalues"], rtol=1e-9, atol=1e-9)
    assert runner.invoke(app, ["check", str(_case(tmp_path, str(path)))]).exit_code == 0


def test_xacro_args_reach_the_expansion(tmp_path):
    path = arm6_xacro(tmp_path / "Acme")
    longer = _analysis([str(_case(tmp_path, str(path), 'xacro_args = { forearm = 0.5 }'))])
    preset = _analysis(["arm6"])
    assert not np.allclose(longer["eigenvalues"], preset["eigenvalues"], rtol=1e-6)
    urdf = expand_xacro(path, {"forearm": "0.5"})
    assert 'xyz="0 0 0.5"' in urdf and "xacro:" not in urdf


def test_an_undefined_name_is_reported_with_file_and_line(tmp_path):
    path = tmp_path / "bad.urdf.xacro"
    path.write_text('<?xml version="1.0"?>\n<robot name="r" '
                    'xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
                    '  <xacro:property name="a" value="2"/>\n'
                    '  <link name="l"><visual><geometry><box size="${a * b}"/></geometry>'
                    '</visual></link>\n</robot>\n')
    with pytest.raises(CaseError, match=rf"{path}, line 4: name 'b' is not defined"):
        expand_xacro(path)


def test_a_missing_package_in_find_lists_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    path = tmp_path / "x.xacro"
    path.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                    '<xacro:include filename="$(find nopkg)/a.xacro"/></robot>')
    result = runner.invoke(app, ["check", str(_case(tmp_path, str(path))), "--json"])
    assert result.exit_code == 2
    error = json.loads(result.stdout.splitlines()[0])
    assert "$(find nopkg)" in error["error"] and "no package.xml in" in error["error"]
    assert error["key"] == "robot.urdf"


def test_malformed_xacro_names_file_and_line(tmp_path):
    path = tmp_path / "m.xacro"
    path.write_text('<robot name="r">\n<link name="l"\n</robot>\n')
    with pytest.raises(CaseError, match=rf"{path}, line 3"):
        expand_xacro(path)
    shutil.rmtree(tmp_path, ignore_errors=True)
