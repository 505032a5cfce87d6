"""Points per second of `fts-analyze sweep`, for both kinds.

Run by hand: python benchmarks/bench_sweep.py
- 1-DOF: a 2000 x 1000 grid over (M_d, K_d), vectorised closed forms, one core;
- 1-DOF rows to text: the CSV and JSON text of 1e6 rows (sweep_text.RowText), CPU per row of
  the computation and of the formatting, and a streamed sweep with both outputs, in this
  process and with the workers beside the writer (wall);
- planar: paper-L over (Lambda_d[0], K_d[0]), every check per point, one and two processes;
- planar linearizations alone: the closed-form linearization at rest plus its eigenvalues.
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from fts_analysis.case.document import build_case, load_case
from fts_analysis.loops.build import planar_loop
from fts_analysis.sweep.evaluate import document_at, parse_grids, run_sweep
from fts_analysis.sweep.output import CsvRows, JsonRows
from fts_analysis.sweep.points import evaluate_chunk
from fts_analysis.sweep.row_text import RowText
from fts_analysis.sweep.stream import chunk_points, chunk_size, stream_sweep


def best_of(runs: int, sweep) -> float:
    rates = []
    for _ in range(runs):
        result = sweep()
        rates.append(result.table.shape[0] / result.compute_seconds)
    return max(rates)


def text_rates() -> None:
    """CPU per row of computing and formatting 1e6 1-DOF rows, then whole streamed sweeps."""
    doc = load_case("one-dof", []).document
    axes = parse_grids(["impedance.inertia=0.2:5:1000", "impedance.stiffness=10:1e4:1000"],
                       doc, table=False)
    step, total = chunk_size(doc, axes), 10**6
    bounds = [(a, min(a + step, total)) for a in range(0, total, step)]
    begin = time.process_time()
    tables = [evaluate_chunk(doc, axes, chunk_points(axes, *b)) for b in bounds]
    print(f"1-DOF rows computed: {(time.process_time() - begin) / total * 1e9:6.0f} ns CPU/row")
    for style in ("csv", "json"):
        rows = RowText(style, axes)
        begin = time.process_time()
        for (first, _), table in zip(bounds, tables):
            rows(table, first).encode("ascii")
        print(f"1-DOF rows as {style:4s} text: {(time.process_time() - begin) / total * 1e9:6.0f}"
              " ns CPU/row")
    busy = os.getloadavg()[0] >= 2 * (os.cpu_count() or 1)  # then --jobs 0 stays here too
    for jobs, how in ((1, "in this process"), (0, "in this process (load average >= 2x cores)"
                                                   if busy else "workers beside the writer")):
        with open(os.devnull, "wb") as csv, tempfile.TemporaryFile() as spool:
            begin = time.perf_counter()
            stream_sweep(doc, axes, [CsvRows(csv, (), axes), JsonRows(spool, axes)], jobs=jobs,
                         overlap=True)
            seconds = time.perf_counter() - begin
        print(f"1-DOF sweep, CSV and JSON, {how}: {total / seconds:12,.0f} rows/s (wall)")


def main() -> None:
    for variant in ("basic", "compensated"):
        doc = load_case("one-dof", [f"admittance.variant={variant}"]).document
        axes = parse_grids(["impedance.inertia=0.2:5:2000", "impedance.stiffness=10:1e4:1000"],
                           doc, ["impedance.stiffness"])
        rate = best_of(3, lambda: run_sweep(doc, axes))
        print(f"1-DOF {variant:12s} 2,000,000 points: {rate:12,.0f} points/s")

    text_rates()

    doc = load_case("paper-L").document
    axes = parse_grids(["impedance.inertia[0]=0.5:10:40", "impedance.stiffness[0]=10:1000:25"],
                       doc)
    for jobs in (1, 2):
        result = run_sweep(doc, axes, jobs=jobs)
        rate = result.table.shape[0] / result.compute_seconds
        print(f"planar, all checks, {jobs} process(es), 1,000 points: {rate:8,.0f} points/s "
              "(process start-up included)")

    points = np.stack(np.meshgrid(axes[0].values, axes[1].values, indexing="ij"), -1)
    loops = [planar_loop(build_case(document_at(doc, axes, p))) for p in points.reshape(-1, 2)]
    start = time.perf_counter()
    for loop in loops:
        a, _ = loop.linearize_at_rest()
        np.linalg.eigvals(a)
    rate = len(loops) / (time.perf_counter() - start)
    print(f"planar linearization at rest + eigenvalues, 1 process: {rate:8,.0f} per second")


if __name__ == "__main__":
    main()
