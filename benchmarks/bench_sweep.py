"""Points per second of `fts-analyze sweep`, for both kinds.

Run by hand: python benchmarks/bench_sweep.py
- 1-DOF: a 2000 x 1000 grid over (M_d, K_d), vectorised closed forms, one core;
- planar: paper-L over (Lambda_d[0], K_d[0]), every check per point, one and two processes;
- planar linearizations alone: the closed-form linearization at rest plus its eigenvalues.
"""

from __future__ import annotations

import time

import numpy as np

from fts_analysis.analysis.cartesian import planar_loop
from fts_analysis.case import build_case, load_case
from fts_analysis.sweep import document_at, parse_grids, run_sweep


def best_of(runs: int, sweep) -> float:
    rates = []
    for _ in range(runs):
        result = sweep()
        rates.append(result.table.shape[0] / result.compute_seconds)
    return max(rates)


def main() -> None:
    for variant in ("basic", "compensated"):
        doc = load_case("one-dof", [f"admittance.variant={variant}"]).document
        axes = parse_grids(["impedance.inertia=0.2:5:2000", "impedance.stiffness=10:1e4:1000"],
                           doc, ["impedance.stiffness"])
        rate = best_of(3, lambda: run_sweep(doc, axes))
        print(f"1-DOF {variant:12s} 2,000,000 points: {rate:12,.0f} points/s")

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
