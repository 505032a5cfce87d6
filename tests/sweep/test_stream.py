"""A streamed sweep (rows written chunk by chunk, no table kept) writes the bytes of the
held-table route: np.savetxt of the table and json.dumps of its to_json_dict, whose head is
recomputed here from the whole table (the pre-streaming formulas)."""

from __future__ import annotations

import io
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.case.document import load_case
from fts_analysis.sweep import evaluate as sweeping
from fts_analysis.sweep import stream
from fts_analysis.sweep.grid import grid_points
from fts_analysis.sweep.output import CsvRows, JsonRows, write_json_spooled
from fts_analysis.sweep.points import evaluate_chunk
from fts_analysis.sweep.stream import chunk_points

# M_d = M = 1 kg exactly at the middle inertia: undefined points (NaN columns, every check 0);
# the design (M_d = 5, K_d = 100) inside the grid, a log axis
GRID = ["impedance.inertia=0.5:1.5:3", "impedance.stiffness=10:1e4:1500"]
LOG = ["impedance.stiffness"]


def held_texts(doc, axes, tmp_path, seconds: float) -> tuple[str, str]:
    """(CSV, JSON) of the held table, by np.savetxt and json.dumps, at ``seconds``."""
    held = replace(sweeping.with_design_verdict(sweeping.run_sweep(doc, axes), doc),
                   compute_seconds=seconds)
    np.savetxt(tmp_path / "held.csv", held.table, delimiter=",", fmt="%.17g",
               header=",".join(held.columns), comments="")
    return (tmp_path / "held.csv").read_text(encoding="latin-1"), json.dumps(
        held.to_json_dict()) + "\n"


def whole_table_head(result) -> dict:
    """The JSON head's numbers from the whole table at once (the formulas before streaming)."""
    table = result.table
    passed = np.all(table[:, [result.columns.index(c) for c in result.check_names]] > 0, axis=1)
    margin = table[:, result.columns.index("max_real_eig")]
    failing = ~passed
    scale = [(a, np.log10 if a.log else (lambda v: v)) for a in result.axes]
    unit = np.column_stack([(f(table[failing, i]) - f(a.values[0])) / (f(a.values[-1]) -
                                                                       f(a.values[0]))
                            for i, (a, f) in enumerate(scale)])
    origin = np.array([(f(v) - f(a.values[0])) / (f(a.values[-1]) - f(a.values[0]))
                       for (a, f), v in zip(scale, result.design)])
    distances = np.linalg.norm(unit - origin, axis=1)
    nearest = int(np.argmin(distances))
    return {"points": table.shape[0], "stable_points": int(table[:, 2].sum()),
            "passing_points": int(passed.sum()),
            "max_real_eig_range": [float(np.nanmin(margin)), float(np.nanmax(margin))],
            "distance": float(distances[nearest]),
            "nearest_failure": [float(v) for v in table[failing][nearest, :len(result.axes)]]}


@pytest.mark.parametrize("workers", [2, 0], ids=["workers-beside", "one-process"])
def test_the_cli_streams_the_bytes_of_the_held_table(tmp_path, monkeypatch, workers):
    monkeypatch.setitem(stream.CHUNK, "one-dof", 1000)  # chunks across CHUNK_ROWS blocks
    monkeypatch.setattr("fts_analysis.sweep.stream._workers", lambda cores: workers)
    out = CliRunner().invoke(app, ["sweep", "one-dof", *[a for g in GRID for a in ("--grid", g)],
                                   "--log", LOG[0], "--csv", str(tmp_path / "map.csv"),
                                   "--json", "--quiet"])
    assert out.exit_code == 0, out.output
    streamed = json.loads(out.stdout)
    doc = load_case("one-dof", []).document
    axes = sweeping.parse_grids(GRID, doc, LOG)
    csv_text, json_text = held_texts(doc, axes, tmp_path, streamed["compute_seconds"])
    assert (tmp_path / "map.csv").read_text(encoding="latin-1") == csv_text
    assert out.stdout == json_text
    assert "null" in json_text and streamed["points"] == 4500
    # the head against the whole table at once (M_d = 0.5 and 1 fail; M_d = 1.5 passes)
    reference = whole_table_head(sweeping.run_sweep(doc, axes))
    design = streamed["design"]
    assert {k: streamed[k] for k in ("points", "stable_points", "passing_points",
                                     "max_real_eig_range")} == {
        k: reference[k] for k in ("points", "stable_points", "passing_points",
                                  "max_real_eig_range")}
    assert design["distance"] == reference["distance"]
    assert list(design["nearest_failure"].values()) == reference["nearest_failure"]
    assert streamed["stable_points"] == 1500 and streamed["passing_points"] > 0


@pytest.mark.parametrize("jobs", [1, 2])
def test_streamed_planar_rows_come_in_grid_order(tmp_path, jobs):
    """Several chunks of 64 points through a process pool: rows in the grid's order."""
    doc = load_case("paper-L", []).document
    axes = sweeping.parse_grids(["impedance.damping[0]=5:80:150"], doc)
    csv, spool, text = io.BytesIO(), io.BytesIO(), io.StringIO()
    summary = sweeping.stream_sweep(doc, axes, [CsvRows(csv, sweeping.sweep_columns(doc, axes)[0]),
                                       JsonRows(spool)], jobs=jobs)
    write_json_spooled(summary, spool, text)
    held = sweeping.run_sweep(doc, axes, jobs=1)
    np.savetxt(tmp_path / "held.csv", held.table, delimiter=",", fmt="%.17g",
               header=",".join(held.columns), comments="")
    assert csv.getvalue() == (tmp_path / "held.csv").read_bytes()
    assert text.getvalue() == json.dumps(replace(
        held, compute_seconds=summary.compute_seconds).to_json_dict()) + "\n"


def test_chunk_points_are_the_rows_of_the_whole_grid():
    doc = load_case("one-dof", []).document
    axes = sweeping.parse_grids(["impedance.inertia=0.5:3:7", "impedance.stiffness=10:1e4:11"],
                                doc, ["impedance.stiffness"])
    whole = grid_points(axes)
    for first, stop in ((0, 77), (3, 4), (10, 60), (76, 77)):
        np.testing.assert_array_equal(chunk_points(axes, first, stop), whole[first:stop])


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_chunks_of_whole_grid_rows_give_the_bits_of_any_chunking(variant):
    """A chunk of whole rows is computed on a column and a row of axis values (broadcast);
    chunks that cut rows, single rows and one point each on the points' columns."""
    from fts_analysis.sweep.closed_form_rows import grid_block

    doc = load_case("one-dof", [f"admittance.variant={variant}"]).document
    axes = sweeping.parse_grids(["impedance.inertia=0.2:3:40", "impedance.stiffness=10:1e4:50"],
                                doc, ["impedance.stiffness"])  # M_d = M = 1 is not a point
    axes = (replace(axes[0], values=np.append(axes[0].values, 1.0)), axes[1])  # now it is
    total = 41 * 50
    assert [np.shape(v) for v in grid_block(chunk_points(axes, 100, 300))] == [(4, 1), (1, 50)]
    assert [np.shape(v) for v in grid_block(chunk_points(axes, 110, 140))] == [(1, 1), (1, 30)]
    assert [np.shape(v) for v in grid_block(chunk_points(axes, 110, 160))] == [(50,), (50,)]
    tables = [np.concatenate([evaluate_chunk(doc, axes, chunk_points(axes, a, min(a + step,
                                                                                  total)))
                              for a in range(0, total, step)]).view(np.int64)
              for step in (500, 499, 50, 37, 1, total)]
    for table in tables[1:]:
        np.testing.assert_array_equal(table, tables[0])
    assert np.isnan(tables[0].view(float)[-50:, 3]).all()  # the undefined row


def test_the_design_verdict_beside_the_sweep_is_the_one_computed_here():
    from fts_analysis.sweep.stream import beside

    for overrides in ([], ["impedance.inertia=0.5"], ["impedance.inertia=1.0"]):  # pass, fail,
        doc = load_case("one-dof", overrides).document  # and not defined (M_d = M)
        assert beside(sweeping.design_verdict, doc)() == sweeping.design_verdict(doc)
    with pytest.raises(ZeroDivisionError):
        beside(divmod, 1, 0)()


def test_a_streamed_sweep_keeps_grids_only_when_asked():
    doc = load_case("one-dof", ["admittance.variant=compensated"]).document
    axes = sweeping.parse_grids(["impedance.stiffness=10:1e4:50",
                                 "position_controller.p=100:1e4:40"], doc)
    bare, kept = sweeping.stream_sweep(doc, axes), sweeping.stream_sweep(doc, axes, grids=True)
    assert bare.verdict is None and bare.margin is None
    with pytest.raises(ValueError, match="grids=True"):
        bare.verdict_grid()
    from fts_analysis.plotting.sweep import verdict_grid

    held = sweeping.run_sweep(doc, axes)
    np.testing.assert_array_equal(kept.verdict_grid(), verdict_grid(held))
    np.testing.assert_array_equal(kept.margin_grid(), held.column("max_real_eig"))
    # the paper's boundary K_d = P from the axes alone equals it from the whole grid
    boundary = sweeping.analytic_boundaries(kept, doc)["K_d = P"]
    points = grid_points(axes)
    np.testing.assert_array_equal(boundary, (points[:, 1] - points[:, 0]).reshape(50, 40))
    assert math.prod(boundary.shape) == kept.points == 2000


@pytest.mark.skipif((__import__("os").cpu_count() or 1) < 2, reason="one core: no worker")
def test_a_large_one_dof_grid_with_outputs_is_computed_and_formatted_beside_the_writer(
        monkeypatch):
    """overlap: worker processes compute and format while this one writes where the machine
    is not busy (the CLI test above runs this route for its bytes); without outputs, with
    --jobs 1 or on a busy machine it stays in this process."""
    from fts_analysis.sweep.stream import _ordered_parts

    monkeypatch.setattr("os.getloadavg", lambda: (0.0, 0.0, 0.0))

    doc = load_case("one-dof", []).document
    axes = sweeping.parse_grids(GRID, doc, LOG)
    columns = sweeping.sweep_columns(doc, axes)[0]
    bounds = [(0, 1000), (1000, 2000), (2000, 3000), (3000, 4000), (4000, 4500)]
    texts = [CsvRows(io.BytesIO(), columns, axes), JsonRows(io.BytesIO(), axes)]
    routes = {(jobs, overlap): _ordered_parts(doc, axes, iter(bounds), 5, "local", None, jobs,
                                              texts if overlap else None, evaluate_chunk)
              for jobs, overlap in ((0, True), (0, False), (1, True))}
    assert {key: elsewhere for key, (_, elsewhere) in routes.items()} == {
        (0, True): True, (0, False): False, (1, True): False}
    # a chunk's text is a view of a reused buffer, valid until the next chunk: copied here
    parts = {key: [(rows, made and [bytes(text) for text in made]) for rows, made in parts]
             for key, (parts, _) in routes.items()}
    held = sweeping.run_sweep(doc, axes).table
    for key, chunks in parts.items():
        np.testing.assert_array_equal(np.concatenate([rows for rows, _ in chunks]), held)
    made = [made for _, made in parts[0, True]]
    assert [[sink.text(rows, first) for sink in texts] for (rows, _), (first, _) in
            zip(parts[1, True], bounds)] == made
    monkeypatch.setattr("os.getloadavg", lambda: (2.0 * __import__("os").cpu_count(), 0, 0))
    assert _ordered_parts(doc, axes, iter(bounds), 5, "local", None, 0, texts,
                          evaluate_chunk)[1] is False
