"""What produced a report: the tool, the libraries, Python and the platform (no imports of the
libraries themselves: their installed metadata is enough and costs nothing)."""

from __future__ import annotations

import hashlib
import json
import platform
import subprocess
from importlib import metadata
from pathlib import Path

LIBRARIES = ("numpy", "scipy", "control", "pin", "sympy", "matplotlib", "jinja2")


def environment_rows(version: str) -> list[dict]:
    """Name and version of the tool, each library, Python and the platform."""
    rows = [{"name": "fts-analyze", "version": version},
            {"name": "fts-analyze source", "version": source_revision()}]
    for name in LIBRARIES:
        try:
            found = metadata.version(name)
        except metadata.PackageNotFoundError:
            found = "not installed"
        rows.append({"name": name, "version": found})
    rows.append({"name": "python", "version": f"{platform.python_version()} "
                 f"({platform.python_implementation()})"})
    rows.append({"name": "platform", "version": f"{platform.system()} {platform.release()} "
                 f"{platform.machine()}"})

    return rows


SOURCE_TREE = Path(__file__).resolve().parents[2]  # the checkout that holds fts_analysis/


def source_revision(tree: Path = SOURCE_TREE) -> str:
    """The commit the running code is, read now: ``git rev-parse HEAD`` of the source tree
    with ', modified' where its files differ from that commit (git status), when the tree is
    a git checkout; else the installed package's version (with the commit pip recorded, if
    it was installed from a repository)."""
    if (tree / ".git").exists() and (tree / "fts_analysis").is_dir():
        try:
            head = _git(tree, "rev-parse", "HEAD")
            changed = _git(tree, "status", "--porcelain")
        except (OSError, subprocess.SubprocessError):
            pass
        else:
            return f"git commit {head}" + (", modified (the tree differs from it)"
                                           if changed else ", unmodified")
    try:
        installed = metadata.distribution("fts-analyze")
    except metadata.PackageNotFoundError:
        return "unknown: not a git checkout and not an installed package"
    commit = json.loads(installed.read_text("direct_url.json") or "{}").get(
        "vcs_info", {}).get("commit_id")
    return (f"installed package fts-analyze {installed.version}"
            + (f", from git commit {commit}" if commit else " (no commit recorded)"))


def _git(tree: Path, *args: str) -> str:
    done = subprocess.run(["git", "-C", str(tree), *args], capture_output=True, text=True,
                          timeout=10, check=True)
    return done.stdout.strip()


def sha256_text(text: str) -> str:
    """SHA-256 (hex) of ``text`` in UTF-8."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def sha256_file(path: str) -> str | None:
    """SHA-256 (hex) of a file's bytes, None where ``path`` is not a readable file (a preset)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except (OSError, ValueError):
        return None
