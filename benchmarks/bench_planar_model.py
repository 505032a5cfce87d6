"""One full evaluation of the 3-link PlanarArm: kinematics, all floating-base terms, F_b.

Microseconds per call (best and median of 5 repeats of 20,000 calls; wall and CPU), in this
process. Package names come from internals.py.

Run: python benchmarks/run.py --benchmark planar_model
(or python benchmarks/bench_planar_model.py [run.py's options]).
"""

from __future__ import annotations

import sys

ITEMS = {f"planar model {name}": "us per call" for name in (
    "kinematics(q, dq)", "dynamics(q, dq)", "terms(q, dq)",
    "external_torques(q, f) at the tip", "external_torques(q, f, contact)",
    "base_wrench(q, dq, ddq, f)", "full evaluation (all terms + F_b)")}


def run(rec) -> None:
    import numpy as np
    from internals import Contact, PlanarArm, base_wrench_from_terms, tip_torques

    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    q, dq, ddq = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    f_ext = np.array([1.0, 0.0, 0.0])

    def full_evaluation():
        """Every term at (q, q') in one call, tau_ext of (2) at the tip, and F_b of (5)."""
        kin, dyn = arm.terms(q, dq)
        return base_wrench_from_terms(dyn, ddq, tip_torques(kin, f_ext)[0])

    calls = {
        "kinematics(q, dq)": lambda: arm.kinematics(q, dq),
        "dynamics(q, dq)": lambda: arm.dynamics(q, dq),
        "terms(q, dq)": lambda: arm.terms(q, dq),
        "external_torques(q, f) at the tip": lambda: arm.external_torques(q, f_ext),
        "external_torques(q, f, contact)": lambda: arm.external_torques(q, f_ext,
                                                                        Contact(2, 0.25)),
        "base_wrench(q, dq, ddq, f)": lambda: arm.base_wrench(q, dq, ddq, f_ext),
        "full evaluation (all terms + F_b)": full_evaluation,
    }
    number = 2000 if rec.quick else 20000
    for name, call in calls.items():
        rec.measure(f"planar model {name}", call, repeat=5, number=number, scale=1e6,
                    unit="us")


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "planar_model", *sys.argv[1:]]))
