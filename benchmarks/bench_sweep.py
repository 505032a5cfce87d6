"""Points per second of the sweep in process, for both kinds, and the 1-DOF rows' text.

- 1-DOF: a 2000 x 1000 grid over (M_d, K_d), vectorised closed forms, one core (best of 3,
  points / ``compute_seconds``);
- 1-DOF rows to text: computing 1e6 rows in chunks, their CSV and JSON text (sweep/row_text.py's
  RowText), CPU nanoseconds per row; then a streamed sweep writing both outputs, in this
  process and with the workers beside the writer (rows per second, wall);
- planar: paper-L over (Lambda_d[0], K_d[0]), 1,000 points, every check per point, one and
  two processes (points / ``compute_seconds``, process start-up included);
- planar linearizations alone: the closed-form linearization at rest plus its eigenvalues.
Whole ``cli.py sweep`` processes are bench_commands' "sweep ..." items. Package names come
from internals.py.

Run: python benchmarks/run.py --benchmark sweep
(or python benchmarks/bench_sweep.py [run.py's options]).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

from harness import load as load_average

ITEMS = {
    "in-process sweep one-dof basic 2e6 points": "points/s, one core",
    "in-process sweep one-dof compensated 2e6 points": "points/s, one core",
    "in-process 1-DOF rows computed": "ns CPU per row",
    "in-process 1-DOF rows as csv text": "ns CPU per row",
    "in-process 1-DOF rows as json text": "ns CPU per row",
    "in-process 1-DOF sweep, CSV and JSON, in this process": "rows/s (wall)",
    "in-process 1-DOF sweep, CSV and JSON, workers beside the writer": "rows/s (wall)",
    "in-process sweep paper-L 1000 points, 1 process": "points/s, start-up included",
    "in-process sweep paper-L 1000 points, 2 processes": "points/s, start-up included",
    "in-process planar linearization at rest + eigenvalues": "per second, one process",
}


def run(rec) -> None:
    import numpy as np
    from internals import (
        CsvRows,
        JsonRows,
        RowText,
        build_case,
        chunk_points,
        chunk_size,
        document_at,
        evaluate_chunk,
        load_case,
        parse_grids,
        planar_loop,
        run_sweep,
        stream_sweep,
    )

    size = "0.2:5:200" if rec.quick else "0.2:5:2000"
    for variant in ("basic", "compensated"):
        name = f"in-process sweep one-dof {variant} 2e6 points"
        if rec.wanted(name):
            doc = load_case("one-dof", [f"admittance.variant={variant}"]).document
            axes = parse_grids([f"impedance.inertia={size}", "impedance.stiffness=10:1e4:1000"],
                               doc, ["impedance.stiffness"])
            before, rates, seconds = load_average(), [], []
            for _ in range(rec.repeats(3)):
                result = run_sweep(doc, axes)
                seconds.append(result.compute_seconds)
                rates.append(result.table.shape[0] / result.compute_seconds)
            rec.add(name, rates, None, len(rates), before, unit="points/s",
                    points=int(result.table.shape[0]), compute_seconds=seconds)

    if any(rec.wanted(n) for n in ITEMS if "1-DOF" in n):
        doc = load_case("one-dof", []).document
        count = 100 if rec.quick else 1000
        axes = parse_grids([f"impedance.inertia=0.2:5:{count}",
                            f"impedance.stiffness=10:1e4:{count}"], doc, table=False)
        step, total = chunk_size(doc, axes), count * count
        bounds = [(a, min(a + step, total)) for a in range(0, total, step)]
        before, begin = load_average(), time.process_time()
        tables = [evaluate_chunk(doc, axes, chunk_points(axes, *b)) for b in bounds]
        cpu = (time.process_time() - begin) / total * 1e9
        if rec.wanted("in-process 1-DOF rows computed"):
            rec.add("in-process 1-DOF rows computed", None, [cpu], 1, before, unit="ns/row",
                    rows=total)
        for style in ("csv", "json"):
            rows = RowText(style, axes)
            before, begin = load_average(), time.process_time()
            for (first, _), table in zip(bounds, tables):
                rows(table, first).encode("ascii")
            cpu = (time.process_time() - begin) / total * 1e9
            if rec.wanted(f"in-process 1-DOF rows as {style} text"):
                rec.add(f"in-process 1-DOF rows as {style} text", None, [cpu], 1, before,
                        unit="ns/row", rows=total)
        busy = os.getloadavg()[0] >= 2 * (os.cpu_count() or 1)  # then --jobs 0 stays here too
        for jobs, how in ((1, "in this process"), (0, "workers beside the writer")):
            name = f"in-process 1-DOF sweep, CSV and JSON, {how}"
            if not rec.wanted(name):
                continue
            before = load_average()
            with open(os.devnull, "wb") as csv, tempfile.TemporaryFile() as spool:
                begin = time.perf_counter()
                stream_sweep(doc, axes, [CsvRows(csv, (), axes), JsonRows(spool, axes)],
                             jobs=jobs, overlap=True)
                seconds = time.perf_counter() - begin
            rec.add(name, [total / seconds], None, 1, before, unit="rows/s", rows=total,
                    stayed_in_process=bool(jobs == 0 and busy))

    doc = load_case("paper-L").document
    count = (4, 5) if rec.quick else (40, 25)
    axes = parse_grids([f"impedance.inertia[0]=0.5:10:{count[0]}",
                        f"impedance.stiffness[0]=10:1000:{count[1]}"], doc)
    for jobs in (1, 2):
        name = f"in-process sweep paper-L 1000 points, {jobs} process{'es' if jobs > 1 else ''}"
        if rec.wanted(name):
            before = load_average()
            result = run_sweep(doc, axes, jobs=jobs)
            rec.add(name, [result.table.shape[0] / result.compute_seconds], None, 1, before,
                    unit="points/s", points=int(result.table.shape[0]),
                    compute_seconds=result.compute_seconds)

    name = "in-process planar linearization at rest + eigenvalues"
    if rec.wanted(name):
        points = np.stack(np.meshgrid(axes[0].values, axes[1].values, indexing="ij"), -1)
        loops = [planar_loop(build_case(document_at(doc, axes, p))) for p in points.reshape(-1, 2)]

        def all_loops():
            for loop in loops:
                a, _ = loop.linearize_at_rest()
                np.linalg.eigvals(a)

        record = rec.measure(name, all_loops, repeat=3, warmup=0)
        record["extra"]["loops"] = len(loops)
        record["extra"]["per_second_wall"] = [len(loops) / w for w in record["wall"]]


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "sweep", *sys.argv[1:]]))
