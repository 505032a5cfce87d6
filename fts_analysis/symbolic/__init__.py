"""Symbolic derivations (sympy) of the paper's proofs; never used in a simulation's inner loop."""
