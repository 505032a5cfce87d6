"""Provenance: the commit the code is (and whether its tree is modified), the case's SHA-256,
and where each value came from."""

import hashlib
import shutil
import subprocess

import pytest

from fts_analysis.case.document import load_case, value_origins
from fts_analysis.report.panels import parameter_rows
from fts_analysis.report.provenance import SOURCE_TREE, sha256_file, source_revision

NEEDS_GIT = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")


def git(tree, *args):
    return subprocess.run(["git", "-C", str(tree), *args], capture_output=True, text=True,
                          check=True).stdout.strip()


@NEEDS_GIT
def test_a_git_checkout_names_its_commit_and_says_when_it_is_modified(tmp_path):
    (tmp_path / "fts_analysis").mkdir()
    module = tmp_path / "fts_analysis" / "m.py"
    module.write_text("x = 1\n")
    git(tmp_path, "init", "-q")
    git(tmp_path, "add", ".")
    git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    head = git(tmp_path, "rev-parse", "HEAD")
    assert source_revision(tmp_path) == f"git commit {head}, unmodified"
    module.write_text("x = 2\n")
    assert source_revision(tmp_path).startswith(f"git commit {head}, modified")


def test_outside_a_checkout_the_installed_version_is_named(tmp_path):
    found = source_revision(tmp_path)
    assert found.startswith("installed package fts-analyze ") or found.startswith("unknown")


@NEEDS_GIT
def test_the_report_reads_the_commit_of_the_tree_it_runs_from():
    if not (SOURCE_TREE / ".git").exists():
        pytest.skip("not run from a git checkout")
    assert git(SOURCE_TREE, "rev-parse", "HEAD") in source_revision()


def test_each_value_says_whether_the_preset_an_override_or_the_default_gave_it():
    overrides = ["impedance.stiffness=120.0"]
    case = load_case("one-dof", overrides)
    rows = {r["key"]: r for r in parameter_rows(case, None, value_origins("one-dof", overrides))}
    assert rows["impedance.stiffness"]["origin"] == "--set"
    assert rows["impedance.inertia"]["origin"] == "preset one-dof"
    assert rows["requirements.max_response_error"]["origin"] == "default"  # not in the preset
    assert rows["impedance.stiffness"]["source"] == "override (--set)"


def test_the_case_file_digest_is_the_sha256_of_its_bytes(tmp_path):
    path = tmp_path / "case.toml"
    path.write_bytes(b"kind = 'one-dof'\n")
    assert sha256_file(str(path)) == hashlib.sha256(b"kind = 'one-dof'\n").hexdigest()
    assert sha256_file("one-dof") is None  # a preset: no file of its own
