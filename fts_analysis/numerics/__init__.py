"""numerics/: pure mathematics with no knowledge of robots or cases: the linear flow and the
zero-order hold (flow.py), batched quartic roots (quartic.py), Brent's bounded minimum
(bounded_minimum.py), small dense algebra (small.py) and the BLAS thread limit (threads.py).

May import: the standard library, NumPy, SciPy and threadpoolctl; nothing of this package.
"""
