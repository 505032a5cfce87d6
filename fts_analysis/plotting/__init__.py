"""Figures drawn from results; every function returns a matplotlib Figure (no pyplot state)."""
