"""One AdmittanceController.step (the runtime reference implementation) per robot.

Targets: under 50 us per step for the planar arm, under 100 us for the 6-DOF arm (1 kHz in
Python with room for the driver). Each step filters and delays F_b, evaluates (24) at q_d,
takes the exact step of the admittance and solves the inverse kinematics for the next q_d.
Microseconds per step (5 repeats of 2,000 steps after 200 start-up steps; wall and CPU).
The "(general loop)" items, run when named, build the loop without the fused evaluations
(fast/urdf.py and fast/planar3.py): the before numbers. Package names come from
internals.py.

Run: python benchmarks/run.py --benchmark controller [--only general]
(or python benchmarks/bench_controller.py [run.py's options]).
"""

from __future__ import annotations

import sys

SETTINGS = ["implementation.sample_time=0.001", "implementation.filter_cutoff=100.0",
            "implementation.delay=1"]
ROBOTS = [("paper-L", "basic", "< 50 us"), ("paper-L", "compensated", "< 50 us"),
          ("arm6", "basic", "< 100 us"), ("arm6", "compensated", "< 100 us")]
ITEMS = {}
for _preset, _variant, _target in ROBOTS:
    ITEMS[f"controller step {_preset} {_variant}"] = _target
    ITEMS[f"controller step {_preset} {_variant} (general loop)"] = {
        "target": "before numbers: no fused evaluation", "optional": True}


def run(rec) -> None:
    import numpy as np
    from internals import AdmittanceController, closed_loop, general_loop, load_case

    def controller(preset, overrides, general=False):
        case = load_case(preset, overrides)
        loop = general_loop(closed_loop(case)) if general else closed_loop(case)
        control = AdmittanceController(loop, case.implementation)
        rest = loop.measured_wrench(loop.rest_state(), np.zeros(loop.m))
        wrenches = rest + 0.5 * np.random.default_rng(0).normal(size=(2000, loop.m))
        for w in wrenches[:200]:  # leave the start-up (filter and delay initialisation)
            control.step(w)
        index = iter(range(10**9))
        return lambda: control.step(wrenches[next(index) % 2000])

    number = 200 if rec.quick else 2000
    for preset, variant, _ in ROBOTS:
        overrides = [*SETTINGS, f"admittance.variant={variant}"]
        name = f"controller step {preset} {variant}"
        if rec.wanted(name):
            rec.measure(name, controller(preset, overrides), repeat=5, number=number,
                        scale=1e6, unit="us")
        if rec.wanted(f"{name} (general loop)"):
            step = controller(preset, overrides, general=True)
            rec.measure(f"{name} (general loop)", step, repeat=5, number=number, scale=1e6,
                        unit="us")


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "controller", *sys.argv[1:]]))
