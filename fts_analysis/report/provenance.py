"""What produced a report: the tool, the libraries, Python and the platform (no imports of the
libraries themselves: their installed metadata is enough and costs nothing)."""

from __future__ import annotations

import platform
from importlib import metadata

LIBRARIES = ("numpy", "scipy", "control", "pin", "sympy", "matplotlib", "jinja2")


def environment_rows(version: str) -> list[dict]:
    """Name and version of the tool, each library, Python and the platform."""
    rows = [{"name": "fts-analyze", "version": version}]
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
