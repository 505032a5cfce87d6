"""Time one full evaluation of the 3-link PlanarArm: kinematics, all floating-base terms, F_b.

Run by hand: python benchmarks/bench_planar_model.py
"""

from __future__ import annotations

import timeit

import numpy as np

from fts_analysis.models import PlanarArm


def full_evaluation(arm: PlanarArm, q, dq, ddq, f_ext) -> np.ndarray:
    arm.kinematics(q, dq)
    dyn = arm.dynamics(q, dq)
    tau_b, _ = arm.external_torques(q, f_ext)
    return tau_b - dyn.coupling @ ddq - dyn.base_bias - dyn.base_gravity


def main() -> None:
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    q, dq, ddq = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    f_ext = np.array([1.0, 0.0, 0.0])
    cases = {
        "kinematics(q, dq)": lambda: arm.kinematics(q, dq),
        "dynamics(q, dq)": lambda: arm.dynamics(q, dq),
        "external_torques(q, f)": lambda: arm.external_torques(q, f_ext),
        "full evaluation (all terms + F_b)": lambda: full_evaluation(arm, q, dq, ddq, f_ext),
    }
    for name, call in cases.items():
        number = 20000
        best = min(timeit.repeat(call, number=number, repeat=5)) / number
        print(f"{name:36s} {best * 1e6:8.2f} us")


if __name__ == "__main__":
    main()
