"""The streamed sweep output is byte for byte json.dumps(to_json_dict()) and np.savetxt's CSV."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.sweep import output as sweep_output
from fts_analysis.sweep.evaluate import SweepResult, parse_grids, run_sweep


def savetxt_text(result: SweepResult, path) -> str:
    np.savetxt(path, result.table, delimiter=",", fmt="%.17g", header=",".join(result.columns),
               comments="")
    return path.read_text(encoding="latin-1")


def one_dof_sweep() -> SweepResult:
    """Includes M_d = M exactly (the loop is not defined: NaN columns, every check 0)."""
    doc = load_case("one-dof", []).document
    axes = parse_grids(["impedance.inertia=0.5:1.5:3", "impedance.stiffness=10:1e4:70"], doc,
                       ["impedance.stiffness"])
    return run_sweep(doc, axes)


def synthetic(rows: int) -> SweepResult:
    """Every kind of value: 0/1 runs, negative zero, NaN, infinities, tiny and huge floats."""
    base = one_dof_sweep()
    rng = np.random.default_rng(1)
    table = rng.normal(size=(rows, len(base.columns))) * 10.0 ** rng.integers(-150, 150,
                                                                                (rows, 1))
    flags = [j for j, c in enumerate(base.columns) if c not in
             ("impedance.inertia", "impedance.stiffness", "max_real_eig",
              "effective_stiffness")]
    table[:, flags] = rng.random((rows, len(flags))) > 0.4
    table[4::17, flags[0]] = -0.0  # a 0/1 column with a signed zero: not a flag run
    table[::7, 3] = np.nan
    table[1::11, -1] = np.inf
    table[2::13, -1] = -np.inf
    table[3::5, 3] = -0.0
    table[:, :2] = np.abs(table[:, :2]) + 1.0  # grid values stay inside a log axis's domain
    if rows > 100:  # few distinct values: with both zeros (direct route), with NaN (looked up)
        table[rows // 2:, 3] = rng.choice([-0.0, 0.0, 2.5, np.nan], rows - rows // 2)
        table[rows // 2:, -1] = rng.choice([1.5, np.nan, np.inf, -3.25], rows - rows // 2)
    return SweepResult(base.kind, base.variant, base.axes, base.columns, table, (rows,),
                       base.check_names, 1.0, base.design)


@pytest.mark.parametrize("make", [one_dof_sweep, lambda: synthetic(3 * sweep_output.CHUNK_ROWS
                                                                   + 5),
                                  lambda: synthetic(0)], ids=["one-dof", "synthetic", "empty"])
def test_streamed_json_and_csv_equal_the_direct_routes(make, tmp_path):
    result = make()
    stream = io.StringIO()
    sweep_output.write_json(result, stream)
    assert stream.getvalue() == json.dumps(result.to_json_dict()) + "\n"
    assert json.loads(stream.getvalue())["rows"] == result.to_json_dict()["rows"]
    with open(tmp_path / "fast.csv", "wb") as handle:
        sweep_output.write_csv(result, handle)
    assert (tmp_path / "fast.csv").read_text(encoding="latin-1") == savetxt_text(
        result, tmp_path / "reference.csv")


def test_rows_in_the_json_dict_keep_nulls_for_non_finite_values():
    result = synthetic(50)
    rows = result.to_json_dict()["rows"]
    expected = [[float(v) if np.isfinite(v) else None for v in row] for row in result.table]
    assert rows == expected


def test_spooled_json_into_a_file_and_a_text_stream_are_the_same_bytes(tmp_path):
    """write_json_spooled copies the rows by os.sendfile into a file (a real descriptor) and
    block by block into a text-only stream; both give json.dumps(to_json_dict())."""
    result = synthetic(2 * sweep_output.CHUNK_ROWS + 7)
    expected = json.dumps(result.to_json_dict()) + "\n"
    texts = []
    for target in ("file", "text"):
        with open(tmp_path / "spool", "w+b") as spool:
            rows = sweep_output.JsonRows(spool, result.axes)
            rows(result.table)
            summary = result.summary()
            if target == "text":
                stream = io.StringIO()
                sweep_output.write_json_spooled(summary, spool, stream)
                texts.append(stream.getvalue())
                continue
            with open(tmp_path / "out.json", "w", encoding="ascii") as stream:
                sweep_output.write_json_spooled(summary, spool, stream)
            texts.append((tmp_path / "out.json").read_text(encoding="ascii"))
    assert texts == [expected, expected]
