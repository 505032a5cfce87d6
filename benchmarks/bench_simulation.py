"""Time the paper's 3 s run (paper-L): its integration (``SimulationResult.compute_seconds``),
the whole ``simulate`` call and the sampled outputs, with the fused 3-link loop
(fast/planar3.py) and with the general CartesianLoop, each with the BLAS threads as
shipped and with OPENBLAS_NUM_THREADS=1, idle and beside two busy-loop processes.

Run by hand: python benchmarks/bench_simulation.py [--repeat N] [--variant compensated]
             [--python-control]
Target (issue 15): paper-L 3 s in 20 ms of integration or less. Each setting runs in its own
process (the thread variables act when NumPy loads) and, as api.simulate does, inside
threads.one_blas_thread(); the numbers are the minimum and the
median over the repeats; the integration's CPU time is that of a second run with
simulation.py's clock read as process time; "simulate CPU" is the whole call's.
``--python-control`` also times python-control's input_output_response on the same loop.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import subprocess
import sys
import time
import types
from pathlib import Path

HERE = Path(__file__).resolve()
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "GOTO_NUM_THREADS",
                    "FTS_ANALYZE_SET_THREADS")


def inner(repeat: int, overrides: list[str]) -> None:
    """One setting: print one line per route (fused, general)."""
    import numpy as np

    from fts_analysis.api import closed_loop
    from fts_analysis.case.document import load_case
    from fts_analysis.simulation import continuous as sim

    case = load_case("paper-L", overrides)
    loop = closed_loop(case)
    load = sim.LoadStep(np.asarray(case.load.force, dtype=float), case.load.step_time,
                        case.load.duration)
    wall = sim.time
    for name, route in (("fused", loop), ("general", dataclasses.replace(
            loop, fused_evaluation=False))):
        computes, cpus, integration_cpu = [], [], []
        for _ in range(repeat):
            started = time.process_time()
            result = sim.simulate(route, load, case.axes)
            cpus.append(time.process_time() - started)
            computes.append(result.compute_seconds)
            # the same run with simulation.py's clock on process time: the integration's CPU
            sim.time = types.SimpleNamespace(perf_counter=time.process_time)
            integration_cpu.append(sim.simulate(route, load, case.axes).compute_seconds)
            sim.time = wall
        forces = np.tile(load.force, (result.t.size, 1))
        started = time.process_time()
        sim._sample_outputs(route, result.states, forces)
        outputs = time.process_time() - started
        print(f"  {name:8s} integration (compute_seconds) min {min(computes) * 1e3:6.1f} ms, "
              f"median {statistics.median(computes) * 1e3:6.1f} ms, CPU min "
              f"{min(integration_cpu) * 1e3:6.1f} ms; {result.n_rhs} rhs "
              f"({min(integration_cpu) / result.n_rhs * 1e6:5.1f} us CPU each); simulate CPU "
              f"min {min(cpus) * 1e3:6.1f} ms; sampled outputs CPU {outputs * 1e3:6.1f} ms",
              flush=True)


def python_control(overrides: list[str]) -> None:
    """input_output_response (RK45) on an nlsys wrapping the same (fused) rhs."""
    import control
    import numpy as np

    from fts_analysis.api import closed_loop, simulate
    from fts_analysis.case.document import load_case
    from fts_analysis.simulation.continuous import DEFAULT_ATOL, DEFAULT_RTOL

    case = load_case("paper-L", overrides)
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
    ours = simulate(case)
    final = loop.pose(response.states[:, -1])
    print(f"python-control input_output_response: {seconds * 1e3:8.1f} ms, {calls[0]} rhs "
          f"(RK45), final pose differs by {np.abs(final - ours.pose[-1]).max():.2e}; ours "
          f"{ours.compute_seconds * 1e3:.1f} ms: {seconds / ours.compute_seconds:.0f}x")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--variant", default="basic", choices=("basic", "compensated"))
    parser.add_argument("--python-control", action="store_true")
    parser.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    overrides = [f"admittance.variant={args.variant}"]
    if args.inner:
        from fts_analysis.numerics.threads import one_blas_thread

        with one_blas_thread():  # what api.simulate does around the same work
            inner(args.repeat, overrides)
        return
    print(f"simulate paper-L ({args.variant}), 3 s; repeat {args.repeat}")
    for load in ("idle", "loaded"):
        loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                 for _ in range(2 if load == "loaded" else 0)]
        try:
            for threads in ("shipped", "OPENBLAS=1"):
                env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
                if threads != "shipped":
                    env["OPENBLAS_NUM_THREADS"] = "1"
                uptime = subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout
                print(f"{load}, threads {threads} ({uptime.strip()})", flush=True)
                subprocess.run([sys.executable, str(HERE), "--inner", "--repeat",
                                str(args.repeat), "--variant", args.variant], env=env,
                               check=True)
        finally:
            for process in loops:
                process.kill()
    if args.python_control:
        python_control(overrides)


if __name__ == "__main__":
    main()
