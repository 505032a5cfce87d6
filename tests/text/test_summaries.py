"""Text for people: the resolved case as compact TOML, formulas in unicode, units and times."""

import re
import tomllib

import numpy as np
import pytest
import sympy as sp
from fts_analyze.cli import app
from sympy.parsing.sympy_parser import (
    implicit_multiplication_application,
    parse_expr,
    standard_transformations,
)
from typer.testing import CliRunner

from fts_analysis.case.document import load_case, preset_names
from fts_analysis.case.toml_text import case_toml
from fts_analysis.formulas import unicode_formula
from fts_analysis.text.summaries import duration, matrix_lines

runner = CliRunner()


@pytest.mark.parametrize("preset", preset_names())
def test_show_round_trips_every_preset_with_vectors_on_one_line(preset, tmp_path):
    shown = runner.invoke(app, ["show", preset])
    assert shown.exit_code == 0, shown.output
    path = tmp_path / "case.toml"
    path.write_text(shown.stdout)
    assert load_case(str(path)).document == load_case(preset).document
    lines = shown.stdout.splitlines()
    assert len(lines) < 60  # paper-L printed 121 lines, one list element per line
    assert not [line for line in lines if line.strip().rstrip(",").replace(".", "").isdigit()]
    assert all(line.count("[") == line.count("]") for line in lines if "= [" in line)


def test_full_matrices_are_aligned_rows_and_diagonals_lists():
    doc = {"kind": "planar", "impedance": {"stiffness": [[100.0, -2.5, 0.0], [-2.5, 100.0, 0.0],
                                                         [0.0, 0.0, 10.0]],
                                           "inertia": [[5.0, 0.0], [0.0, 5.0]]}}
    text = case_toml(doc)
    assert tomllib.loads(text) == {"kind": "planar", "impedance": {
        "stiffness": doc["impedance"]["stiffness"], "inertia": [5.0, 5.0]}}
    rows = [line for line in text.splitlines() if line.startswith("    [")]
    assert len(rows) == 3 and len({len(r) for r in rows}) == 1
    assert len({r.index(",") for r in rows}) == 1  # columns line up


def test_matrix_lines_align_columns():
    lines = matrix_lines(np.array([[497.644, 0.8326], [-1.5, 48.7]]), ("x", "rz"))
    assert len({len(line) for line in lines}) == 1
    assert lines[0].split() == ["x", "497.644", "0.8326"]


TRANSFORMS = standard_transformations + (implicit_multiplication_application,)


@pytest.mark.parametrize("expression", [
    "-D*xdot**2 + 2*D*xdot*xdot_d - D*xdot_d**2 - D_d*xdot_d**2",
    "-D*(xdot - xdot_d)**2 - D_d*xdot_d**2 + F_ext*xdot",
    "K_d*P/(K_d + P)"])
def test_unicode_formulas_read_back_as_the_same_expression(expression):
    text = unicode_formula(sp.sympify(expression))
    assert "**" not in text and "*" not in text and "xdot" not in text
    back = (text.replace("ẋ_d", "xdot_d").replace("ẋ", "xdot").replace("²", "**2")
            .replace("−", "-"))
    names = {n: sp.Symbol(n) for n in ("D", "D_d", "K_d", "P", "F_ext", "xdot", "xdot_d")}
    parsed = parse_expr(back, local_dict=names, transformations=TRANSFORMS)
    assert sp.simplify(parsed - sp.sympify(expression, locals=names)) == 0


@pytest.mark.parametrize("seconds, text", [(0.349, "349 ms"), (24.5, "24.5 s"), (3.0, "3 s"),
                                           (1e-4, "0.1 ms")])
def test_times_in_s_or_ms_as_fits(seconds, text):
    assert duration(seconds) == text


def test_analyze_text_gives_units_and_aligned_stiffness():
    one = runner.invoke(app, ["analyze", "one-dof"]).stdout
    assert "x - x0 = 0.0102 m" in one and "98.0392 N/m (desired K_d = 100 N/m)" in one
    assert "ẋ" in one and "**" not in one
    planar = runner.invoke(app, ["analyze", "paper-L"]).stdout.splitlines()
    start = next(i for i, line in enumerate(planar) if line.startswith("effective stiffness"))
    rows = planar[start + 1:start + 4]
    assert [r.split()[0] for r in rows] == ["x", "y", "phi"] and len({len(r) for r in rows}) == 1
    assert "[1 N, 0 N, 0 N m]" in planar[start - 4]  # the equilibrium: load, q, x, x_d
    assert planar[start - 1].startswith("  x_d - x0 = [0.01 m, ")


BARE_NONE = re.compile(r"\bnone\b(?! up to \d)")


@pytest.mark.parametrize("args", [
    ["analyze", "paper-L"],
    ["check", "paper-L", "--set", "implementation.sample_time=0.001"],
    ["contacts", "paper-L"],
    ["contacts", "arm6"],
])
def test_text_fits_100_columns_and_says_what_none_means(args):
    """No line wraps in a 100-column terminal; a margin without a destabilizing spring reads
    'none up to 1e8' (the cap), never a bare 'none'."""
    out = runner.invoke(app, args)
    assert out.exit_code in (0, 1), out.output
    lines = out.stdout.splitlines()
    assert max(len(line) for line in lines) <= 100, max(lines, key=len)
    assert not [line for line in lines if BARE_NONE.search(line)]
    if args[0] == "contacts":
        assert "none up to 1e8" in out.stdout


def test_a_failing_check_states_its_cause_under_the_banner():
    """Under FAIL: one line per failing check with its value and limit, before the details."""
    out = runner.invoke(app, ["check", "paper-L", "--set", "implementation.sample_time=0.001"])
    assert out.exit_code == 1
    text = out.stdout
    banner = text.index("verdict: FAIL: response_fidelity, decay_rate")
    cause = text.index("  FAIL response_fidelity: ", banner)
    assert cause < text.index("eigenvalues") and "(limit 0.25)" in text[cause:cause + 300]
    # the robot as it runs comes first, the ideal continuous loop after it
    assert text.index("loop sampled at T = 0.001 s") < text.index("ideal continuous loop")
