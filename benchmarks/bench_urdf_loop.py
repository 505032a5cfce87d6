"""The arm6 loop in process: the 3 s simulation's integration, the spread of its count of
right-hand sides over round-off, and one right-hand side and its three steps.

Target (issue 15): arm6's 3 s step in 60 ms or less of integration
(SimulationResult.compute_seconds). Items per route ("fused": fast/urdf.py; "general",
run when named: the general CartesianLoop code, the before numbers):
- "integration": wall = ``compute_seconds`` of fresh runs (a new loop and warm start per run,
  as fts_analysis.simulate), CPU = the same span read with simulation/continuous.py's clock on
  process time;
- "ensemble": LSODA's count of right-hand sides is a discontinuous function of round-off: the
  same run with the load scaled by 1 + k 1e-14 (k = 0..K-1, K = 20; far below every tolerance)
  spends anywhere between about 750 and 1,100 right-hand sides on arm6, so one run's count is
  a single draw. The record holds the K counts (``n_rhs``) and integration CPU times:
  compare code by their spread, not by one run's count;
- "rhs (moving x_d)", "setpoints (moving x_d)", "plant", "admittance": CPU microseconds per
  call (best of 5 x 2,000).
- "per rhs PRESET" (arm6, panda; issue 23): ``compute_seconds / n_rhs`` of fresh continuous
  runs (us per evaluation, as of ``simulate --json``), and in the same process "pinocchio
  floor PRESET": Pinocchio's computeAllTerms + getFrameJacobian + rnea for the same URDF
  at a random q, called from Python (us CPU per triple; best of 5 x 2,000). Target: the
  first <= 50 us and <= 5 times the second.
Everything runs inside one BLAS thread, as fts_analysis.simulate does. Package names come from
internals.py.

Run: python benchmarks/run.py --benchmark urdf_loop [--only general]
(or python benchmarks/bench_urdf_loop.py [run.py's options]).
"""

from __future__ import annotations

import dataclasses
import sys
import time

from harness import load as load_average

PRESET = "arm6"
PARTS = {"integration": "integration <= 60 ms",
         "ensemble": "n_rhs spread over loads F (1 + k 1e-14)",
         "rhs (moving x_d)": "us per call", "setpoints (moving x_d)": "us per call",
         "plant": "us per call", "admittance": "us per call"}
FLOOR_PRESETS = ("arm6", "panda")
ITEMS = {}
for _preset in FLOOR_PRESETS:
    ITEMS[f"per rhs {_preset}"] = "compute_seconds / n_rhs <= 50 us and <= 5x the floor"
    ITEMS[f"pinocchio floor {_preset}"] = "computeAllTerms + frame Jacobian + rnea, us"
for _route in ("fused", "general"):
    for _part, _target in PARTS.items():
        ITEMS[f"urdf loop {PRESET} {_route}: {_part}"] = (
            _target if _route == "fused" else {"target": _target, "optional": True})


def run(rec) -> None:
    import numpy as np
    from internals import (
        closed_loop,
        general_loop,
        integration_clock,
        load_case,
        load_step,
        one_blas_thread,
        simulate_loop,
    )

    case = load_case(PRESET)
    load = load_step(case)
    with one_blas_thread():
        for preset in FLOOR_PRESETS:
            per_rhs_and_floor(rec, preset)
        for route in ("fused", "general"):
            name = f"urdf loop {PRESET} {route}"
            if not any(rec.wanted(f"{name}: {part}") for part in PARTS):
                continue

            def fresh_loop():  # as fts_analysis.simulate: a new loop (and warm start) per run
                loop = closed_loop(case)
                return general_loop(loop) if route == "general" else loop

            if rec.wanted(f"{name}: integration"):
                before, wall, cpu, counts = load_average(), [], [], []
                for _ in range(rec.repeats(5)):
                    with integration_clock(time.process_time):
                        cpu.append(simulate_loop(fresh_loop(), load, case.axes).compute_seconds)
                    result = simulate_loop(fresh_loop(), load, case.axes)
                    wall.append(result.compute_seconds)
                    counts.append(result.n_rhs)
                rec.add(f"{name}: integration", wall, cpu, len(wall), before, n_rhs=counts)
            if rec.wanted(f"{name}: ensemble"):
                before, counts, cpu = load_average(), [], []
                with integration_clock(time.process_time):
                    for k in range(3 if rec.quick else 20):
                        scaled = dataclasses.replace(load, force=load.force * (1.0 + k * 1e-14))
                        result = simulate_loop(fresh_loop(), scaled, case.axes)
                        counts.append(result.n_rhs)
                        cpu.append(result.compute_seconds)
                rec.add(f"{name}: ensemble", None, cpu, len(cpu), before, n_rhs=counts,
                        us_per_rhs=float(np.mean(np.array(cpu) / np.array(counts)) * 1e6))
            loop = fresh_loop()
            rng = np.random.default_rng(0)
            z = loop.rest_state() + 1e-3 * rng.normal(size=loop.rest_state().size)
            f = load.force
            q, dq, x_d, dx_d = loop.split(z)
            steps = iter(1e-7 * rng.normal(size=(10**6, loop.m)))
            q_d, dq_d = loop.setpoints(x_d, dx_d)
            ddq, f_b = loop.plant(q, dq, q_d, dq_d, f)
            calls = {
                "rhs (moving x_d)": lambda: loop.rhs(0.0, z + np.concatenate(
                    [np.zeros(2 * loop.n), next(steps), np.zeros(loop.m)]), f),
                "setpoints (moving x_d)": lambda: loop.setpoints(x_d + next(steps), dx_d),
                "plant": lambda: loop.plant(q, dq, q_d, dq_d, f),
                "admittance": lambda: loop.admittance(x_d, dx_d, q_d, dq_d, f_b),
            }
            for part, call in calls.items():
                rec.measure(f"{name}: {part}", call, repeat=5, number=200 if rec.quick else 2000,
                            scale=1e6, unit="us")


def per_rhs_and_floor(rec, preset: str) -> None:
    """compute_seconds / n_rhs of the continuous run beside Pinocchio's floor (see above)."""
    import numpy as np
    from internals import closed_loop, integration_clock, load_case, load_step, simulate_loop

    case = load_case(preset)
    load = load_step(case)
    if rec.wanted(f"per rhs {preset}"):
        before, wall, cpu, counts = load_average(), [], [], []
        for _ in range(rec.repeats(3)):
            with integration_clock(time.process_time):
                result = simulate_loop(closed_loop(case), load, case.axes)
            cpu.append(result.compute_seconds / result.n_rhs * 1e6)
            result = simulate_loop(closed_loop(case), load, case.axes)
            wall.append(result.compute_seconds / result.n_rhs * 1e6)
            counts.append(result.n_rhs)
        rec.add(f"per rhs {preset}", wall, cpu, len(wall), before, unit="us", n_rhs=counts)
    if rec.wanted(f"pinocchio floor {preset}"):
        import pinocchio as pin

        arm = closed_loop(case).model
        model, data = arm.model, arm.model.createData()
        rng = np.random.default_rng(0)
        config = arm.workspace.config.copy()
        config[7:] = arm.q_ref + 0.01 * rng.normal(size=arm.n_joints)
        velocity, acceleration = 0.1 * rng.normal(size=model.nv), rng.normal(size=model.nv)

        def floor():
            pin.computeAllTerms(model, data, config, velocity)
            pin.getFrameJacobian(model, data, arm.end_effector, pin.LOCAL_WORLD_ALIGNED)
            pin.rnea(model, data, config, velocity, acceleration)

        rec.measure(f"pinocchio floor {preset}", floor, repeat=5,
                    number=200 if rec.quick else 2000, scale=1e6, unit="us")


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "urdf_loop", *sys.argv[1:]]))
