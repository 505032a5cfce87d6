"""Time one full evaluation of the 3-link PlanarArm: kinematics, all floating-base terms, F_b.

Run by hand: python benchmarks/bench_planar_model.py
"""

from __future__ import annotations

import timeit

import numpy as np

from fts_analysis.case.sections import Contact
from fts_analysis.models import PlanarArm
from fts_analysis.models.base import base_wrench_from_terms, tip_torques


def full_evaluation(arm: PlanarArm, q, dq, ddq, f_ext) -> np.ndarray:
    """Every term at (q, q') in one call, tau_ext of (2) at the tip, and F_b of (5)."""
    kin, dyn = arm.terms(q, dq)
    tau_b, _ = tip_torques(kin, f_ext)
    return base_wrench_from_terms(dyn, ddq, tau_b)


def main() -> None:
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    q, dq, ddq = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    f_ext = np.array([1.0, 0.0, 0.0])
    cases = {
        "kinematics(q, dq)": lambda: arm.kinematics(q, dq),
        "dynamics(q, dq)": lambda: arm.dynamics(q, dq),
        "terms(q, dq)": lambda: arm.terms(q, dq),
        "external_torques(q, f) at the tip": lambda: arm.external_torques(q, f_ext),
        "external_torques(q, f, contact)": lambda: arm.external_torques(q, f_ext, Contact(2, 0.25)),
        "base_wrench(q, dq, ddq, f)": lambda: arm.base_wrench(q, dq, ddq, f_ext),
        "full evaluation (all terms + F_b)": lambda: full_evaluation(arm, q, dq, ddq, f_ext),
    }
    for name, call in cases.items():
        number = 20000
        best = min(timeit.repeat(call, number=number, repeat=5)) / number
        print(f"{name:36s} {best * 1e6:8.2f} us")


if __name__ == "__main__":
    main()
