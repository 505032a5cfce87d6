"""plotting/: matplotlib figures drawn from results; every function takes a result and returns
a Figure (no pyplot state); matplotlib loads on the first figure.

May import: sweep and everything below it; not text/ (its sibling).
"""
