"""The paper's 3 s run (paper-L) in process: its integration, the whole simulate call and the
sampled outputs, with the fused 3-link loop (fast/planar3.py) and with the general
CartesianLoop, for the (24) and (28) variants.

Target (issue 15): paper-L 3 s in 20 ms of integration or less. As fts_analysis.simulate does,
every run is inside one BLAS thread. Per variant and route, three items: "integration" (wall:
the run's ``compute_seconds``; CPU: the same span of a second run read with
simulation/continuous.py's clock on process time; ``n_rhs``), "simulate call" (the whole call,
wall and CPU) and "sampled outputs" (the outputs of the 3,001 samples). "python-control" (run
when named) times python-control's ``input_output_response`` (RK45) on the same loop. Package
names come from internals.py; ``cli.py simulate paper-L --json`` is bench_commands' "simulate
paper-L".

Run: python benchmarks/run.py --benchmark simulation [--only python-control]
(or python benchmarks/bench_simulation.py [run.py's options]).
"""

from __future__ import annotations

import sys
import time

from harness import load as load_average

VARIANTS = ("basic", "compensated")
ROUTES = ("fused", "general")
ITEMS = {}
for _variant in VARIANTS:
    for _route in ROUTES:
        _name = f"in-process simulate paper-L {_variant} {_route}"
        ITEMS[f"{_name}: integration"] = ("integration <= 20 ms" if _route == "fused"
                                          else "the general loop: before numbers")
        ITEMS[f"{_name}: simulate call"] = "the whole simulate call"
        ITEMS[f"{_name}: sampled outputs"] = "3,001 samples' outputs"
SAMPLED = {  # issue 23: name -> case overrides (paper-L at 1 ms; on the 1e7 N/m sensor)
    "in-process simulate paper-L sampled 1 ms": ["implementation.sample_time=0.001"],
    "in-process simulate paper-L compliant sampled 1 ms": [
        "sensor.stiffness=[1e7, 1e7, 1e7]", "sensor.damping=[100, 100, 1]",
        "sensor.base_mass=0.5", "sensor.base_inertia=0.01", "implementation.sample_time=0.001"],
}
for _name in SAMPLED:
    ITEMS[_name] = ("issue 23: wall = compute_seconds <= 0.3 s (rigid); CPU = the whole "
                    "fts_analysis.simulate call, process time")
ITEMS["python-control input_output_response paper-L"] = {
    "target": "for comparison: RK45 on the same right-hand side", "optional": True}


def run(rec) -> None:
    import numpy as np
    from internals import (
        _sample_outputs,
        closed_loop,
        general_loop,
        integration_clock,
        load_case,
        load_step,
        one_blas_thread,
        simulate_loop,
    )

    repeat = rec.repeats(7)
    with one_blas_thread():  # what fts_analysis.simulate does around the same work
        for variant in VARIANTS:
            case = load_case("paper-L", [f"admittance.variant={variant}"])
            loop = closed_loop(case)
            load = load_step(case)
            for route_name, route in (("fused", loop), ("general", general_loop(loop))):
                name = f"in-process simulate paper-L {variant} {route_name}"
                if not any(rec.wanted(f"{name}: {part}") for part in
                           ("integration", "simulate call", "sampled outputs")):
                    continue
                before = load_average()
                computes, integration_cpu, calls_wall, calls_cpu, counts = [], [], [], [], []
                for _ in range(repeat):
                    started, started_cpu = time.perf_counter(), time.process_time()
                    result = simulate_loop(route, load, case.axes)
                    calls_cpu.append(time.process_time() - started_cpu)
                    calls_wall.append(time.perf_counter() - started)
                    computes.append(result.compute_seconds)
                    counts.append(result.n_rhs)
                    with integration_clock(time.process_time):  # the same span in CPU time
                        integration_cpu.append(
                            simulate_loop(route, load, case.axes).compute_seconds)
                if rec.wanted(f"{name}: integration"):
                    rec.add(f"{name}: integration", computes, integration_cpu, repeat, before,
                            n_rhs=counts)
                if rec.wanted(f"{name}: simulate call"):
                    rec.add(f"{name}: simulate call", calls_wall, calls_cpu, repeat, before)
                forces = np.tile(load.force, (result.t.size, 1))
                rec.measure(f"{name}: sampled outputs",
                            lambda: _sample_outputs(route, result.states, forces), repeat=3,
                            samples=int(result.t.size))
        if rec.wanted("python-control input_output_response paper-L"):
            python_control(rec)
    sampled_runs(rec)


def sampled_runs(rec) -> None:
    """The sampled runs of issue 23 through fts_analysis.simulate: wall = compute_seconds,
    CPU = the call's process time (less sensitive to the machine's load)."""
    from internals import load_case, simulate

    for name, overrides in SAMPLED.items():
        if not rec.wanted(name):
            continue
        case = load_case("paper-L", overrides)
        before, wall, cpu, counts = load_average(), [], [], []
        for _ in range(rec.repeats(3)):
            started = time.process_time()
            result = simulate(case)
            cpu.append(time.process_time() - started)
            wall.append(result.compute_seconds)
            counts.append(result.n_rhs)
        rec.add(name, wall, cpu, len(wall), before, n_rhs=counts)


def python_control(rec) -> None:
    """input_output_response (RK45) on an nlsys wrapping the same (fused) rhs."""
    import control
    import numpy as np
    from internals import DEFAULT_ATOL, DEFAULT_RTOL, closed_loop, load_case, simulate

    case = load_case("paper-L")
    loop = closed_loop(case)
    calls = [0]

    def update(t, z, u, params):
        calls[0] += 1
        return loop.rhs(t, z, np.asarray(u, float))

    system = control.nlsys(update, None, inputs=3, states=12, name="admittance loop")
    times = np.linspace(0.0, case.load.duration, 3001)
    force = np.tile(np.asarray(case.load.force, float)[:, None], (1, times.size))
    responses = []

    def one():
        calls[0] = 0
        responses.append(control.input_output_response(
            system, times, force, loop.rest_state(),
            solve_ivp_kwargs={"rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL}))

    record = rec.measure("python-control input_output_response paper-L", one, repeat=1,
                         warmup=0)
    ours = simulate(case)
    final = loop.pose(responses[-1].states[:, -1])
    record["extra"].update(n_rhs=calls[0], ours_compute_seconds=ours.compute_seconds,
                           final_pose_difference=float(np.abs(final - ours.pose[-1]).max()))


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "simulation", *sys.argv[1:]]))
