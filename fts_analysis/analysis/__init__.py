"""Analysis of closed loops: equilibrium, linearization, eigenvalues, checks, frequency response."""
