"""The resolved case as TOML that people read: vectors on one line, diagonal matrices as their
diagonal, full matrices as aligned rows, and file paths relative to the case file."""

from __future__ import annotations

import json
import math
import os
import re
from importlib import resources
from pathlib import Path

import numpy as np

BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(name: str) -> str:
    return name if BARE_KEY.match(name) else json.dumps(name, ensure_ascii=False)


def _scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    return json.dumps(str(value), ensure_ascii=False)  # a TOML basic string


def _is_matrix(value) -> bool:
    return (isinstance(value, list) and len(value) > 0
            and all(isinstance(r, list) and r and all(isinstance(v, (int, float)) and
                                                      not isinstance(v, bool) for v in r)
                    for r in value))


def _value(value, indent: int) -> str:
    if _is_matrix(value):
        matrix = np.array(value, dtype=float)
        square = matrix.shape[0] == matrix.shape[1]
        if square and not np.count_nonzero(matrix - np.diag(np.diag(matrix))):
            return "[" + ", ".join(_scalar(float(v)) for v in np.diag(matrix)) + "]"
        cells = [[_scalar(v) for v in row] for row in value]
        width = max(len(c) for row in cells for c in row)
        pad = " " * (indent + 4)
        rows = [pad + "[" + ", ".join(c.rjust(width) for c in row) + "]," for row in cells]
        return "[\n" + "\n".join(rows) + "\n" + " " * indent + "]"
    if isinstance(value, list):
        return "[" + ", ".join(_value(v, indent) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(v, indent)}" for k, v in value.items()) + "}"
    return _scalar(value)


def _table(values: dict) -> list[str]:
    return [f"{_key(k)} = {_value(v, 0)}" for k, v in values.items()]


def relative_paths(document: dict, folder: Path | None) -> dict:
    """A copy of ``document`` whose ``robot.urdf`` is relative to ``folder`` (the case file's)."""
    doc = {k: (dict(v) if isinstance(v, dict) else v) for k, v in document.items()}
    robot = doc.get("robot")
    if folder is not None and isinstance(robot, dict) and isinstance(robot.get("urdf"), str):
        path = Path(robot["urdf"])
        if path.is_absolute():
            robot["urdf"] = Path(os.path.relpath(path, folder)).as_posix()
    return doc


def case_toml(document: dict) -> str:
    """TOML text of a case document (``tomllib.loads`` of it gives the same values back)."""
    plain = {k: v for k, v in document.items() if not isinstance(v, (dict, list))
             or (isinstance(v, list) and not (v and all(isinstance(t, dict) for t in v)))}
    lines = _table(plain)
    for name, values in document.items():
        if isinstance(values, dict):
            lines += ["", f"[{_key(name)}]", *_table(values)]
        elif isinstance(values, list) and values and all(isinstance(t, dict) for t in values):
            for entry in values:
                lines += ["", f"[[{_key(name)}]]", *_table(entry)]
    return "\n".join(lines) + "\n"


def case_folder(source: str) -> Path | None:
    """The folder a case's relative paths are relative to: the case file's, or the presets'."""
    path = Path(source)
    if path.is_file():
        return path.resolve().parent
    return Path(str(resources.files("fts_analysis.case.presets")))
