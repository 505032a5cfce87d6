"""simulation/: nonlinear time-domain runs of the closed loop under a load step: the continuous
loop by LSODA (continuous.py), the sampled controller on the continuous plant (sampled.py),
and ``simulate`` of a case (run.py).

May import: case, models, fast, loops, numerics, errors; not analysis/ (its sibling).
"""
