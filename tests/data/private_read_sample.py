"""A module that reads private names of another (tests/test_architecture.py checks the checker)."""

from fts_analysis.fast.urdf import _solve
from fts_analysis.fast import urdf

_solve, urdf._solve
