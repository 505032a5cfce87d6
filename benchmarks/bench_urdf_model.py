"""Time one full evaluation of the arm6 URDF model through Pinocchio (6 joints, free-flyer root).

Run by hand: python benchmarks/bench_urdf_model.py
"Full evaluation": every term the closed loop reads at (q, q'): x, J, J_b, J' q', M, M_c,
C q', C_1 q', g, g_b (UrdfArm.terms), and F_b of (5) from them.
"""

from __future__ import annotations

import timeit
from pathlib import Path

import numpy as np

from fts_analysis.models.base import base_wrench_from_terms, tip_torques
from fts_analysis.models.urdf_arm import load_urdf_arm

URDF = Path(__file__).parent.parent / "fts_analysis" / "case" / "presets" / "arm6.urdf"


def main() -> None:
    q0 = np.array([0.0, -1.2, 1.5, -1.87, -1.5708, 0.0])
    arm = load_urdf_arm(str(URDF), "base_link", "tool0", q0, (0.0, 0.0, -9.81), "spatial",
                        "ft_sensor")
    rng = np.random.default_rng(0)
    q, dq, ddq = q0 + 0.1 * rng.normal(size=6), rng.normal(size=6), rng.normal(size=6)
    f_ext = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def full_evaluation():
        kin, dyn = arm.terms(q, dq)
        return base_wrench_from_terms(dyn, ddq, tip_torques(kin, f_ext)[0])

    cases = {
        "kinematics(q)": lambda: arm.kinematics(q),
        "kinematics(q, dq) with J' q'": lambda: arm.kinematics(q, dq),
        "terms(q, 0) (at rest)": lambda: arm.terms(q, np.zeros(6)),
        "terms(q, dq)": lambda: arm.terms(q, dq),
        "full evaluation (all terms + F_b)": full_evaluation,
        "full evaluation at rest": lambda: base_wrench_from_terms(
            arm.terms(q, np.zeros(6))[1], ddq, np.zeros(6)),
    }
    for name, call in cases.items():
        number = 5000
        best = min(timeit.repeat(call, number=number, repeat=5)) / number
        print(f"{name:36s} {best * 1e6:8.2f} us")


if __name__ == "__main__":
    main()
