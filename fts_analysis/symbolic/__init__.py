"""symbolic/: development-time sympy derivations of the paper's proofs and the generators of
generated/. Nothing that runs imports it (an import-linter contract).
"""
