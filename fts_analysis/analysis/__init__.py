"""analysis/: linear analysis of closed loops and every check: equilibrium, linearization,
eigenvalues, passivity, margins, requirements, frequency response, contacts on the body, and
``analyze`` / ``contact_map`` of a case (run.py).

May import: case, models, fast, loops, numerics, generated, formulas, errors; not
simulation/ (its sibling).
"""
