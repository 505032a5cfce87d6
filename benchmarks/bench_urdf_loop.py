"""The arm6 loop in process: one right-hand side, the 3 s simulation's integration, CPU time.

Run by hand: python benchmarks/bench_urdf_loop.py [--general] [--repeat N] [--ensemble K]
Target (issue 15): arm6's 3 s step in 60 ms or less of integration
(SimulationResult.compute_seconds). The machine is shared, so beside the wall-clock
compute_seconds this prints the CPU time of the same integration (process time, best of
--repeat), and the per-call CPU time of the right-hand side and its three steps
(set-points, plant, admittance). ``--general`` runs the general CartesianLoop code (no fused
URDF steps) for the before numbers.

LSODA's count of right-hand sides is a discontinuous function of round-off: the same run with
the load scaled by 1 + k 1e-14 (a change far below every tolerance) spends anywhere between
about 750 and 1,100 right-hand sides on arm6, so the one unperturbed run is a single draw and
any change of the evaluation's round-off draws again. ``--ensemble K`` (default 20) therefore
also runs K such runs (k = 0..K-1) and prints the count's and the integration CPU's spread:
compare code by these, not by one run's count.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.numerics.threads import one_blas_thread
from fts_analysis.simulation import continuous as sim


def per_call(fn, number=2000, repeat=5) -> float:
    """Best CPU microseconds per call of fn()."""
    fn()
    best = np.inf
    for _ in range(repeat):
        started = time.process_time()
        for _ in range(number):
            fn()
        best = min(best, (time.process_time() - started) / number)
    return best * 1e6


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--general", action="store_true")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--preset", default="arm6")
    parser.add_argument("--ensemble", type=int, default=20)
    args = parser.parse_args()
    case = load_case(args.preset)

    def fresh_loop():  # as api.simulate: a new loop (and warm start) per run
        loop = api.closed_loop(case)
        return dataclasses.replace(loop, fused_evaluation=False) if args.general else loop

    loop = fresh_loop()
    load = sim.LoadStep(np.asarray(case.load.force, dtype=float), case.load.step_time,
                        case.load.duration)
    with one_blas_thread():
        wall, cpu = [], []
        for _ in range(args.repeat):
            clock = sim.time.perf_counter
            sim.time.perf_counter = time.process_time  # the same span, in CPU time
            try:
                cpu.append(sim.simulate(fresh_loop(), load, case.axes).compute_seconds)
            finally:
                sim.time.perf_counter = clock
            result = sim.simulate(fresh_loop(), load, case.axes)
            wall.append(result.compute_seconds)
        rng = np.random.default_rng(0)
        z = loop.rest_state() + 1e-3 * rng.normal(size=loop.rest_state().size)
        f = load.force
        q, dq, x_d, dx_d = loop.split(z)
        steps = iter(1e-7 * rng.normal(size=(10**6, loop.m)))
        q_d, dq_d = loop.setpoints(x_d, dx_d)
        ddq, f_b = loop.plant(q, dq, q_d, dq_d, f)
        timings = {
            "rhs (moving x_d)": per_call(lambda: loop.rhs(0.0, z + np.concatenate(
                [np.zeros(2 * loop.n), next(steps), np.zeros(loop.m)]), f)),
            "setpoints (moving x_d)": per_call(lambda: loop.setpoints(x_d + next(steps), dx_d)),
            "plant": per_call(lambda: loop.plant(q, dq, q_d, dq_d, f)),
            "admittance": per_call(lambda: loop.admittance(x_d, dx_d, q_d, dq_d, f_b)),
        }
        counts, seconds = ensemble(fresh_loop, load, case.axes, args.ensemble)
    route = "general" if args.general else "fused"
    print(f"{args.preset} ({route}): n_rhs {result.n_rhs}, integration CPU best "
          f"{min(cpu) * 1e3:.1f} ms (median {np.median(cpu) * 1e3:.1f}), compute_seconds "
          f"best {min(wall) * 1e3:.1f} ms (median {np.median(wall) * 1e3:.1f})")
    print(f"  over {args.ensemble} loads F (1 + k 1e-14): n_rhs min {counts.min()} median "
          f"{np.median(counts):.0f} mean {counts.mean():.0f} max {counts.max()}; integration CPU "
          f"median {np.median(seconds) * 1e3:.1f} ms, mean {seconds.mean() * 1e3:.1f} ms, "
          f"{(seconds / counts).mean() * 1e6:.1f} us per right-hand side")
    for name, us in timings.items():
        print(f"  {name:24s} {us:7.1f} us CPU")


def ensemble(fresh_loop, load, axes, count: int):
    """(n_rhs (K,), integration CPU seconds (K,)) of the run under the loads F (1 + k 1e-14)."""
    counts, seconds = [], []
    clock = sim.time.perf_counter
    sim.time.perf_counter = time.process_time
    try:
        for k in range(count):
            scaled = dataclasses.replace(load, force=load.force * (1.0 + k * 1e-14))
            result = sim.simulate(fresh_loop(), scaled, axes)
            counts.append(result.n_rhs)
            seconds.append(result.compute_seconds)
    finally:
        sim.time.perf_counter = clock
    return np.array(counts), np.array(seconds)


if __name__ == "__main__":
    main()
