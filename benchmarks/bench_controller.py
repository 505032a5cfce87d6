"""Time one AdmittanceController.step (the runtime reference implementation) per robot.

Run by hand: python benchmarks/bench_controller.py [--general]
(``--general``: without the fused evaluations of fast/urdf.py and planar3_fused.py,
for before numbers.)
Targets: under 50 us per step for the planar arm, under 100 us for the 6-DOF arm (1 kHz in
Python with room for the driver). Each step filters and delays F_b, evaluates (24) at q_d,
takes the exact step of the admittance and solves the inverse kinematics for the next q_d.
"""

from __future__ import annotations

import sys
import time
import timeit

import numpy as np

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.loops.controller import AdmittanceController


def time_steps(preset: str, overrides: list[str], timer=time.perf_counter) -> float:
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
    return min(timeit.repeat(one_step, number=number, repeat=5, timer=timer)) / number


def main() -> None:
    if "--general" in sys.argv:  # the general CartesianLoop code only (before numbers)
        from fts_analysis.models.planar_arm import PlanarArm
        from fts_analysis.models.urdf_arm import UrdfArm

        PlanarArm.fused_loop = UrdfArm.fused_loop = lambda self, loop: None
    settings = ["implementation.sample_time=0.001", "implementation.filter_cutoff=100.0",
                "implementation.delay=1"]
    for preset, variant in (("paper-L", "basic"), ("paper-L", "compensated"), ("arm6", "basic"),
                            ("arm6", "compensated")):
        overrides = [*settings, f"admittance.variant={variant}"]
        seconds = time_steps(preset, overrides)
        cpu = time_steps(preset, overrides, time.process_time)
        print(f"{preset:8s} {variant:12s} step: {seconds * 1e6:7.1f} us wall, "
              f"{cpu * 1e6:7.1f} us CPU (best of 5 x 2,000)")


if __name__ == "__main__":
    main()
