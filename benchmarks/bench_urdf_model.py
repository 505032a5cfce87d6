"""One full evaluation of the arm6 URDF model through Pinocchio (6 joints, free-flyer root).

"Full evaluation": every term the closed loop reads at (q, q'): x, J, J_b, J' q', M, M_c,
C q', C_1 q', g, g_b (the model's terms), and F_b of (5) from them. Microseconds per call
(5 repeats of 5,000 calls; wall and CPU). The model is the arm6 preset's (its loop's model).
Package names come from internals.py.

Run: python benchmarks/run.py --benchmark urdf_model
(or python benchmarks/bench_urdf_model.py [run.py's options]).
"""

from __future__ import annotations

import sys

ITEMS = {f"urdf model arm6 {name}": "us per call" for name in (
    "kinematics(q)", "kinematics(q, dq) with J' q'", "terms(q, 0) (at rest)", "terms(q, dq)",
    "full evaluation (all terms + F_b)", "full evaluation at rest")}


def run(rec) -> None:
    import numpy as np
    from internals import base_wrench_from_terms, closed_loop, load_case, tip_torques

    case = load_case("arm6")
    arm = closed_loop(case).model
    q0 = np.asarray(case.robot.q0, dtype=float)
    rng = np.random.default_rng(0)
    q, dq, ddq = q0 + 0.1 * rng.normal(size=6), rng.normal(size=6), rng.normal(size=6)
    f_ext = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def full_evaluation():
        kin, dyn = arm.terms(q, dq)
        return base_wrench_from_terms(dyn, ddq, tip_torques(kin, f_ext)[0])

    calls = {
        "kinematics(q)": lambda: arm.kinematics(q),
        "kinematics(q, dq) with J' q'": lambda: arm.kinematics(q, dq),
        "terms(q, 0) (at rest)": lambda: arm.terms(q, np.zeros(6)),
        "terms(q, dq)": lambda: arm.terms(q, dq),
        "full evaluation (all terms + F_b)": full_evaluation,
        "full evaluation at rest": lambda: base_wrench_from_terms(
            arm.terms(q, np.zeros(6))[1], ddq, np.zeros(6)),
    }
    number = 500 if rec.quick else 5000
    for name, call in calls.items():
        rec.measure(f"urdf model arm6 {name}", call, repeat=5, number=number, scale=1e6,
                    unit="us")


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "urdf_model", *sys.argv[1:]]))
