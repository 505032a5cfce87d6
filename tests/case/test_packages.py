"""package:// and $(find NAME) looked up as ROS does (case/packages.py, issue 27)."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.case.packages import find_package
from fts_analysis.errors import CaseError
from fts_analysis.models.urdf_source import resolve_uri

runner = CliRunner()
PRESETS = Path(__file__).parents[2] / "fts_analysis" / "case" / "presets"
URI = "package://acme_arm6_description/urdf/arm6.urdf"


def _package(folder: Path, name: str) -> Path:
    (folder / "urdf").mkdir(parents=True)
    (folder / "package.xml").write_text(f"<package format='3'><name>{name}</name></package>")
    shutil.copy(PRESETS / "arm6.urdf", folder / "urdf" / "arm6.urdf")
    return folder


def test_two_folders_below_ros_package_path_in_a_folder_named_otherwise(tmp_path, monkeypatch):
    _package(tmp_path / "ws" / "src" / "Acme_Robots_Description", "acme_arm6_description")
    _package(tmp_path / "ws" / "src" / "other_pkg", "other_pkg")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ws"))
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    found = resolve_uri(URI)
    assert found == tmp_path / "ws/src/Acme_Robots_Description/urdf/arm6.urdf"
    case = tmp_path / "case.toml"
    text = (PRESETS / "arm6.toml").read_text().replace('"arm6.urdf"', f'"{URI}"')
    case.write_text(text)
    ours = runner.invoke(app, ["analyze", str(case), "--json"])
    preset = runner.invoke(app, ["analyze", "arm6", "--json"])
    assert ours.exit_code == preset.exit_code == 0, ours.output
    a, b = json.loads(ours.stdout), json.loads(preset.stdout)
    assert a["passed"] == b["passed"]
    assert np.allclose(a["eigenvalues"], b["eigenvalues"], rtol=1e-9, atol=1e-9)


def test_package_xml_above_the_case_file(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    folder = _package(tmp_path / "some_folder", "acme_arm6_description")
    (folder / "config").mkdir()
    case = folder / "config" / "case.toml"
    case.write_text((PRESETS / "arm6.toml").read_text().replace('"arm6.urdf"', f'"{URI}"'))
    result = runner.invoke(app, ["check", str(case)])
    assert result.exit_code == 0, result.output
    # not searched below: from the workspace root the package is not found without the path
    assert find_package("acme_arm6_description", tmp_path)[0] is None


def test_ament_prefix_path_share(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    _package(tmp_path / "install" / "share" / "acme_arm6_description", "acme_arm6_description")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "install"))
    assert resolve_uri(URI) == tmp_path / "install/share/acme_arm6_description/urdf/arm6.urdf"


def test_an_unresolved_package_lists_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ws"))
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "prefix"))
    (tmp_path / "ws").mkdir()
    with pytest.raises(CaseError) as err:
        resolve_uri(URI, start=tmp_path)
    message = str(err.value)
    assert "looked in:" in message
    for place in (f"{tmp_path / 'ws'} (ROS_PACKAGE_PATH, recursively)",
                  f"{tmp_path / 'prefix' / 'share' / 'acme_arm6_description'} (AMENT_PREFIX_PATH)",
                  f"{tmp_path / 'ws' / 'acme_arm6_description'} (folder name)",
                  f"no package.xml in {tmp_path}"):
        assert place in message
    assert err.value.key == "robot.urdf"
