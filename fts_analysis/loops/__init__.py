"""loops/: the closed loop as the paper writes it, composed of parts: the plant (4) under the
joint PD (25), the measured base wrench F_b (5) and the admittance (24)/(28) (cartesian.py), on
a rigid or compliant base, with an environment, continuous or sampled (the controller as it
runs, controller.py); the loop of a case (build.py).

May import: case, models, fast, numerics, generated, errors.
"""
