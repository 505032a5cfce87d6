"""Time one AdmittanceController.step (the runtime reference implementation) per robot.

Run by hand: python benchmarks/bench_controller.py
Targets: under 50 us per step for the planar arm, under 100 us for the 6-DOF arm (1 kHz in
Python with room for the driver). Each step filters and delays F_b, evaluates (24) at q_d,
takes the exact step of the admittance and solves the inverse kinematics for the next q_d.
"""

from __future__ import annotations

import timeit

import numpy as np

from fts_analysis import api
from fts_analysis.case import load_case
from fts_analysis.controller import AdmittanceController


def time_steps(preset: str, overrides: list[str]) -> float:
    case = load_case(preset, overrides)
    loop = api.closed_loop(case)
    controller = AdmittanceController(loop, case.implementation)
    rest = loop.measured_wrench(loop.rest_state(), np.zeros(loop.m))
    rng = np.random.default_rng(0)
    wrenches = rest + 0.5 * rng.normal(size=(2000, loop.m))
    for w in wrenches[:200]:  # leave the start-up (filter and delay initialisation)
        controller.step(w)
    index = iter(range(10**9))

    def one_step():
        controller.step(wrenches[next(index) % 2000])

    number = 2000
    return min(timeit.repeat(one_step, number=number, repeat=5)) / number


def main() -> None:
    settings = ["implementation.sample_time=0.001", "implementation.filter_cutoff=100.0",
                "implementation.delay=1"]
    for preset, variant in (("paper-L", "basic"), ("paper-L", "compensated"), ("arm6", "basic"),
                            ("arm6", "compensated")):
        seconds = time_steps(preset, [*settings, f"admittance.variant={variant}"])
        print(f"{preset:8s} {variant:12s} step: {seconds * 1e6:7.1f} us")


if __name__ == "__main__":
    main()
