"""impedance.damping_ratio: D_d from the ratio, M_d and K_d by the double diagonalization the
joint PD uses; checked against the 1-DOF closed form, per axis on a diagonal planar case, and
against the modes of M_d s^2 + D_d s + K_d for a coupled one."""

import math

import numpy as np
import pytest
import scipy.linalg
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.analysis.one_dof import analyze_one_dof
from fts_analysis.case.document import build_case, load_case
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import CaseError
from fts_analysis.sweep.evaluate import parse_grids, run_sweep

runner = CliRunner()


def _one_dof(write_case, one_dof_doc, **impedance):
    one_dof_doc["impedance"] = {"inertia": 5.0, "stiffness": 100.0, **impedance}
    return write_case(one_dof_doc)


@pytest.mark.parametrize("zeta, m_d, k_d", [(0.7, 5.0, 100.0), (1.0, 2.5, 4000.0),
                                            (0.3, 0.02, 7.5)])
def test_one_dof_closed_form(write_case, one_dof_doc, zeta, m_d, k_d):
    one_dof_doc["impedance"] = {"inertia": m_d, "stiffness": k_d, "damping_ratio": zeta}
    case = load_case(write_case(one_dof_doc))
    # D_d = 2 zeta sqrt(M_d K_d), to rounding
    assert case.impedance.damping == pytest.approx(2 * zeta * math.sqrt(m_d * k_d), rel=1e-14)


def test_one_dof_analysis_equals_the_case_with_that_damping(write_case, one_dof_doc):
    with_ratio = load_case(_one_dof(write_case, one_dof_doc, damping_ratio=0.7))
    d_d = 2 * 0.7 * math.sqrt(5.0 * 100.0)
    given = load_case("one-dof", [f"impedance.damping={d_d!r}"])
    np.testing.assert_allclose(np.sort_complex(analyze_one_dof(with_ratio).eigenvalues),
                               np.sort_complex(analyze_one_dof(given).eigenvalues), rtol=1e-9)


def _planar_damping(impedance: dict) -> np.ndarray:
    doc = load_case("paper-L").document
    doc["impedance"] = impedance
    return build_case(validate_document(doc)).impedance.damping


def test_diagonal_planar_case_per_axis():
    m_d, k_d, zeta = [4.0, 6.0, 0.5], [150.0, 300.0, 40.0], 0.8
    damping = _planar_damping({"inertia": m_d, "stiffness": k_d, "damping_ratio": zeta})
    expected = np.diag([2 * zeta * math.sqrt(m * k) for m, k in zip(m_d, k_d)])
    np.testing.assert_allclose(damping, expected, rtol=1e-13, atol=1e-12)


def test_coupled_planar_case_has_every_mode_at_the_ratio():
    """Second route: the modes of M_d s^2 + D_d s + K_d from the generalized eigenproblem
    K_d v = w^2 M_d v are s = -zeta w +- j w sqrt(1 - zeta^2)."""
    m_d = [[4.0, 0.5, 0.2], [0.5, 6.0, -0.3], [0.2, -0.3, 0.5]]
    k_d = [[150.0, 20.0, 0.0], [20.0, 300.0, 5.0], [0.0, 5.0, 40.0]]
    zeta = 0.6
    damping = _planar_damping({"inertia": m_d, "stiffness": k_d, "damping_ratio": zeta})
    m, k = np.array(m_d), np.array(k_d)
    a = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, damping)]])
    w = np.sqrt(scipy.linalg.eigh(k, m, eigvals_only=True))
    expected = np.concatenate([-zeta * w + 1j * w * math.sqrt(1 - zeta**2),
                               -zeta * w - 1j * w * math.sqrt(1 - zeta**2)])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a)),
                               np.sort_complex(expected), rtol=1e-10)
    np.testing.assert_allclose(damping, damping.T, atol=1e-12)


def test_one_dof_sweep_recomputes_the_damping_at_each_point(write_case, one_dof_doc):
    doc = load_case(_one_dof(write_case, one_dof_doc, damping_ratio=0.7)).document
    result = run_sweep(doc, parse_grids(["impedance.stiffness=50:5000:7"], doc))
    for row in result.table:
        point = dict(zip(result.columns, row.tolist()))
        d_d = 2 * 0.7 * math.sqrt(5.0 * point["impedance.stiffness"])
        given = load_case("one-dof", [f"impedance.damping={d_d!r}",
                                      f"impedance.stiffness={point['impedance.stiffness']!r}"])
        worst = analyze_one_dof(given).eigenvalues.real.max()
        assert point["max_real_eig"] == pytest.approx(worst, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("impedance, message", [
    ({"damping": 31.3, "damping_ratio": 0.7},
     r"^case keys 'impedance.damping' = 31.3 and 'impedance.damping_ratio' = 0.7 are both "
     r"given; expected one of them"),
    ({}, r"^case key 'impedance.damping' is missing; give impedance.damping or "
         r"impedance.damping_ratio$"),
    ({"damping_ratio": -1.0}, r"^case key 'impedance.damping_ratio' = -1: must be > 0$"),
])
def test_bad_damping_keys_exit_2_with_one_line(write_case, one_dof_doc, impedance, message):
    path = _one_dof(write_case, one_dof_doc, **impedance)
    with pytest.raises(CaseError, match=message):
        load_case(path)
    result = runner.invoke(app, ["check", path])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_both_keys_are_refused_for_a_planar_case():
    with pytest.raises(CaseError, match=r"are both given"):
        _planar_damping({"inertia": [4.0, 4.0, 0.5], "stiffness": [150.0, 150.0, 40.0],
                         "damping": [30.0, 30.0, 5.0], "damping_ratio": 0.7})
