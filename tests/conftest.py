"""Shared fixtures: case documents and files written on the fly."""

from __future__ import annotations

import copy

from fts_analysis.numerics.threads import limit_environment

limit_environment()  # one BLAS thread for the suite, as the CLI does (unless the user chose)

import pytest  # noqa: E402
import tomli_w  # noqa: E402

ONE_DOF_DOC = {
    "kind": "one-dof",
    "name": "test mass",
    "robot": {"mass": 1.0},
    "impedance": {"inertia": 5.0, "damping": 31.3, "stiffness": 100.0},
    "position_controller": {"p": 5000.0, "damping_ratio": 0.7},
    "admittance": {"variant": "basic"},
    "load": {"force": 1.0, "step_time": 0.0, "duration": 3.0},
}


@pytest.fixture
def one_dof_doc() -> dict:
    return copy.deepcopy(ONE_DOF_DOC)


@pytest.fixture
def write_case(tmp_path):
    """Write a case document (dict) or raw text to a TOML file and return its path as str."""

    def write(content, name: str = "case.toml") -> str:
        path = tmp_path / name
        text = content if isinstance(content, str) else tomli_w.dumps(content)
        path.write_text(text)
        return str(path)

    return write
