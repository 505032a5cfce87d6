"""Time the paper's 3 s run (paper-L, basic) and python-control's input_output_response on the
same closed loop, at the same tolerances.

Run by hand: python benchmarks/bench_simulation.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from fts_analysis.api import closed_loop, simulate
from fts_analysis.case import load_case
from fts_analysis.simulation import DEFAULT_ATOL, DEFAULT_RTOL


def ours(case, repeat: int) -> tuple[float, int]:
    runs = [simulate(case) for _ in range(repeat)]
    return statistics.median(r.compute_seconds for r in runs), runs[0].n_rhs


def python_control(case) -> tuple[float, int, float]:
    """input_output_response on an nlsys wrapping the same rhs; returns (seconds, n_rhs, error)."""
    import control

    loop = closed_loop(case)
    calls = [0]

    def update(t, z, u, params):
        calls[0] += 1
        return loop.rhs(t, z, np.asarray(u, float))

    system = control.nlsys(update, None, inputs=3, states=12, name="admittance loop")
    times = np.linspace(0.0, case.load.duration, 3001)
    force = np.tile(np.asarray(case.load.force, float)[:, None], (1, times.size))
    started = time.perf_counter()
    response = control.input_output_response(
        system, times, force, loop.rest_state(),
        solve_ivp_kwargs={"rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL})
    seconds = time.perf_counter() - started
    final = loop.pose(response.states[:, -1])
    return seconds, calls[0], final


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    case = load_case("paper-L")
    seconds, n_rhs = ours(case, args.repeat)
    print(f"fts-analyze simulate paper-L (3 s): {seconds * 1e3:8.1f} ms compute, {n_rhs} rhs, "
          f"{seconds / n_rhs * 1e6:.1f} us per rhs, {3.0 / seconds:.0f}x real time")
    base_seconds, base_rhs, final = python_control(case)
    ref = simulate(case).pose[-1]
    print(f"python-control input_output_response: {base_seconds * 1e3:8.1f} ms, {base_rhs} rhs "
          f"(RK45), final pose differs by {np.abs(final - ref).max():.2e}")
    print(f"ratio: {base_seconds / seconds:.1f}x faster than python-control")


if __name__ == "__main__":
    main()
